<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="SemiActiveCar"
  guid="{c9e2f4a6-8b1d-4e3c-a5f7-2d9b6c1e8f30}"
  description="The integrated model of &quot;Optimization of mechatronic systems: application to a modern car equipped with a semi-active suspension&quot;: the car on the four-poster rig (as CarPlant), its four CVSA dampers, the semi-active controller of its section 5 (modal transform, leaky integral controllers, proportional pitch gain, inverse damper model, current bias; controller_mode 0 is the car without controller) and the rig's road, in one unit. The controller samples the corner body accelerations and rattle velocities at every communication point and holds its currents over the step, as the coupled CarPlant and SuspensionController do under a Gauss-Seidel master. Outputs include the comfort and handling objectives of the paper's eqs. 6 and 7, updated every step."
  author="suspension-fmu developers"
  version="0.1.0"
  license="MIT"
  generationTool="suspension-fmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="SemiActiveCar"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="%"/>
    <Unit name="1"/>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N.m.s2/rad"><BaseUnit kg="1" m="2" rad="-1"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Calls of the FMI functions that change the instance's state"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal"/>
    <Category name="logStatusPending" description="Messages with status fmi2Pending"/>
    <Category name="logAll" description="All messages"/>
    <Category name="logModel" description="Model diagnostics: static equilibrium, failed steps"/>
  </LogCategories>

  <DefaultExperiment startTime="0.0" stopTime="12.0" stepSize="0.001"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="a_body_FL" valueReference="100" causality="output" variability="continuous" initial="calculated"
        description="Vertical (global z) acceleration of the chassis point S1 (the coil-over's upper mount) of the front left corner">
      <Real unit="m/s2" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="a_body_FR" valueReference="101" causality="output" variability="continuous" initial="calculated"
        description="Vertical (global z) acceleration of the chassis point S1 (the coil-over's upper mount) of the front right corner">
      <Real unit="m/s2" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="a_body_RL" valueReference="102" causality="output" variability="continuous" initial="calculated"
        description="Vertical (global z) acceleration of the chassis point S1 (the coil-over's upper mount) of the rear left corner">
      <Real unit="m/s2" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="a_body_RR" valueReference="103" causality="output" variability="continuous" initial="calculated"
        description="Vertical (global z) acceleration of the chassis point S1 (the coil-over's upper mount) of the rear right corner">
      <Real unit="m/s2" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="v_rattle_FL" valueReference="104" causality="output" variability="continuous" initial="calculated"
        description="Rate of change of the front left coil-over length S1-S4, extension positive">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="v_rattle_FR" valueReference="105" causality="output" variability="continuous" initial="calculated"
        description="Rate of change of the front right coil-over length S1-S4, extension positive">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="v_rattle_RL" valueReference="106" causality="output" variability="continuous" initial="calculated"
        description="Rate of change of the rear left coil-over length S1-S4, extension positive">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="v_rattle_RR" valueReference="107" causality="output" variability="continuous" initial="calculated"
        description="Rate of change of the rear right coil-over length S1-S4, extension positive">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="rattle_FL" valueReference="108" causality="output" variability="continuous" initial="calculated"
        description="Length of the front left coil-over S1-S4 minus its design length, extension positive">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="rattle_FR" valueReference="109" causality="output" variability="continuous" initial="calculated"
        description="Length of the front right coil-over S1-S4 minus its design length, extension positive">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="rattle_RL" valueReference="110" causality="output" variability="continuous" initial="calculated"
        description="Length of the rear left coil-over S1-S4 minus its design length, extension positive">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="rattle_RR" valueReference="111" causality="output" variability="continuous" initial="calculated"
        description="Length of the rear right coil-over S1-S4 minus its design length, extension positive">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="F_tyre_FL" valueReference="112" causality="output" variability="continuous" initial="calculated"
        description="Vertical tyre force of the front left wheel (never negative: the wheel may leave the post)">
      <Real unit="N" nominal="5000.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="F_tyre_FR" valueReference="113" causality="output" variability="continuous" initial="calculated"
        description="Vertical tyre force of the front right wheel (never negative: the wheel may leave the post)">
      <Real unit="N" nominal="5000.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="F_tyre_RL" valueReference="114" causality="output" variability="continuous" initial="calculated"
        description="Vertical tyre force of the rear left wheel (never negative: the wheel may leave the post)">
      <Real unit="N" nominal="5000.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="F_tyre_RR" valueReference="115" causality="output" variability="continuous" initial="calculated"
        description="Vertical tyre force of the rear right wheel (never negative: the wheel may leave the post)">
      <Real unit="N" nominal="5000.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="damper_force_FL" valueReference="116" causality="output" variability="continuous" initial="calculated"
        description="Force of the front left damper along S1-S4, tension positive (it resists extension)">
      <Real unit="N" nominal="1000.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="damper_force_FR" valueReference="117" causality="output" variability="continuous" initial="calculated"
        description="Force of the front right damper along S1-S4, tension positive (it resists extension)">
      <Real unit="N" nominal="1000.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="damper_force_RL" valueReference="118" causality="output" variability="continuous" initial="calculated"
        description="Force of the rear left damper along S1-S4, tension positive (it resists extension)">
      <Real unit="N" nominal="1000.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="damper_force_RR" valueReference="119" causality="output" variability="continuous" initial="calculated"
        description="Force of the rear right damper along S1-S4, tension positive (it resists extension)">
      <Real unit="N" nominal="1000.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="i_valve_FL" valueReference="120" causality="output" variability="continuous" initial="calculated"
        description="Valve current the controller commands to the front left damper over the step (i_passive in passive mode)">
      <Real unit="A" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="i_valve_FR" valueReference="121" causality="output" variability="continuous" initial="calculated"
        description="Valve current the controller commands to the front right damper over the step (i_passive in passive mode)">
      <Real unit="A" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="i_valve_RL" valueReference="122" causality="output" variability="continuous" initial="calculated"
        description="Valve current the controller commands to the rear left damper over the step (i_passive in passive mode)">
      <Real unit="A" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="i_valve_RR" valueReference="123" causality="output" variability="continuous" initial="calculated"
        description="Valve current the controller commands to the rear right damper over the step (i_passive in passive mode)">
      <Real unit="A" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="heave" valueReference="124" causality="output" variability="continuous" initial="calculated"
        description="Height of the chassis CoG above its design position">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="roll" valueReference="125" causality="output" variability="continuous" initial="calculated"
        description="Roll angle of the chassis (about x, left side up positive; Rxyz Cardan angle)">
      <Real unit="rad" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="pitch" valueReference="126" causality="output" variability="continuous" initial="calculated"
        description="Pitch angle of the chassis (about y, nose down positive; Rxyz Cardan angle)">
      <Real unit="rad" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="heave_rate" valueReference="127" causality="output" variability="continuous" initial="calculated"
        description="Vertical velocity of the chassis CoG">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="roll_rate" valueReference="128" causality="output" variability="continuous" initial="calculated"
        description="Rate of the roll angle">
      <Real unit="rad/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="pitch_rate" valueReference="129" causality="output" variability="continuous" initial="calculated"
        description="Rate of the pitch angle">
      <Real unit="rad/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="heave_acceleration" valueReference="130" causality="output" variability="continuous" initial="calculated"
        description="Vertical acceleration of the chassis CoG">
      <Real unit="m/s2" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="roll_acceleration" valueReference="131" causality="output" variability="continuous" initial="calculated"
        description="Second derivative of the roll angle">
      <Real unit="rad/s2" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="pitch_acceleration" valueReference="132" causality="output" variability="continuous" initial="calculated"
        description="Second derivative of the pitch angle">
      <Real unit="rad/s2" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="f_comfort" valueReference="133" causality="output" variability="continuous" initial="calculated"
        description="Comfort objective of the paper (its eq. 6): the mean over the four corners of the RMS of a_body over [2 s, t] (0 before 2 s)">
      <Real unit="m/s2" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="f_handling" valueReference="134" causality="output" variability="continuous" initial="calculated"
        description="Handling objective of the paper (its eq. 7): the mean over the wheels of the minimum over [2 s, t] of F_tyre / F_static, in per cent (100 before 2 s)">
      <Real unit="%" nominal="50.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="travel_rms" valueReference="135" causality="output" variability="continuous" initial="calculated"
        description="Mean over the corners of the RMS of rattle over [2 s, t]">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="tyre_load_rms" valueReference="136" causality="output" variability="continuous" initial="calculated"
        description="Mean over the wheels of the RMS of F_tyre - F_static over [2 s, t]">
      <Real unit="N" nominal="500.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="a_wk_rms" valueReference="137" causality="output" variability="continuous" initial="calculated"
        description="ISO 2631-1 Wk-weighted RMS of the vertical acceleration of the chassis CoG over [2 s, t]">
      <Real unit="m/s2" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="constraint_violation" valueReference="138" causality="output" variability="continuous" initial="calculated"
        description="2-norm of the multibody position constraints after the step">
      <Real unit="m" nominal="1e-10"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="velocity_violation" valueReference="139" causality="output" variability="continuous" initial="calculated"
        description="2-norm of the multibody velocity constraints after the step">
      <Real unit="m/s" nominal="1e-10"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="chassis_mass" valueReference="1000" causality="parameter" variability="fixed"
        description="Mass of the chassis (the sprung body); 300 to 5000 kg, from a quadricycle&apos;s body to a heavy SUV&apos;s (a car&apos;s is 700 to 3000 kg)">
      <Real unit="kg" start="1660.0" min="300.0" max="5000.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="chassis_Ixx" valueReference="1001" causality="parameter" variability="fixed"
        description="Principal moment of inertia I_xx of the chassis about its CoG, 150 to 3000 kg m2 (cars: 250 to 1200); with chassis_mass, a radius of gyration sqrt(I_xx / chassis_mass) below 0.3 m is refused naming it: not a car body (a car&apos;s are 0.5 to 0.7 m in roll, 1.1 to 1.5 m in pitch and yaw; such bodies&apos; modes lie beyond what the multibody step integrates, their runs ended with corner accelerations of 300 to 1500 m/s^2)">
      <Real unit="kg.m2" start="600.0" min="150.0" max="3000.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="chassis_Iyy" valueReference="1002" causality="parameter" variability="fixed"
        description="Principal moment of inertia I_yy of the chassis about its CoG, 500 to 15000 kg m2 (cars: 800 to 6000); with chassis_mass, a radius of gyration sqrt(I_yy / chassis_mass) below 0.3 m is refused naming it: not a car body (a car&apos;s are 0.5 to 0.7 m in roll, 1.1 to 1.5 m in pitch and yaw; such bodies&apos; modes lie beyond what the multibody step integrates, their runs ended with corner accelerations of 300 to 1500 m/s^2)">
      <Real unit="kg.m2" start="2800.0" min="500.0" max="15000.0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="chassis_Izz" valueReference="1003" causality="parameter" variability="fixed"
        description="Principal moment of inertia I_zz of the chassis about its CoG, 500 to 15000 kg m2 (cars: 900 to 7000); with chassis_mass, a radius of gyration sqrt(I_zz / chassis_mass) below 0.3 m is refused naming it: not a car body (a car&apos;s are 0.5 to 0.7 m in roll, 1.1 to 1.5 m in pitch and yaw; such bodies&apos; modes lie beyond what the multibody step integrates, their runs ended with corner accelerations of 300 to 1500 m/s^2)">
      <Real unit="kg.m2" start="3100.0" min="500.0" max="15000.0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="lower_arm_mass_front" valueReference="1004" causality="parameter" variability="fixed"
        description="Mass of each front lower arm">
      <Real unit="kg" start="5.0" min="0.1" max="100.0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="upper_arm_mass_front" valueReference="1005" causality="parameter" variability="fixed"
        description="Mass of each front upper arm">
      <Real unit="kg" start="3.0" min="0.1" max="100.0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="knuckle_mass_front" valueReference="1006" causality="parameter" variability="fixed"
        description="Mass of each front knuckle with its wheel (tyre, rim, hub and brake); 10 to 150 kg (the heaviest SUVs&apos; are below 100 kg; wheels of 144 to 390 kg under a 241 to 2010 kg body ran to corner accelerations of 55 to 1500 m/s^2); at least 10 kg: a car's wheel and knuckle weigh 20 to 50 kg (the default 42 kg), and a lighter one on the stiffest tyre (2 MN/m) and damper has wheel modes the explicit 1 ms multibody step does not integrate stably (designs with 1.7 kg knuckles ran unstable: body accelerations of 8e4 m/s^2, steps 31 times slower, or a failed projection)">
      <Real unit="kg" start="42.0" min="10.0" max="150.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="spring_stiffness_front" valueReference="1007" causality="parameter" variability="fixed"
        description="Stiffness of each front coil spring (along S1-S4)">
      <Real unit="N/m" start="71600.0" min="1000.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="spring_free_length_front" valueReference="1008" causality="parameter" variability="fixed"
        description="Free length of each front coil spring; with the default the design position is the static equilibrium at the design load">
      <Real unit="m" start="0.550832837" min="0.3" max="1.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="damping_front" valueReference="1009" causality="parameter" variability="fixed"
        description="Coefficient of each front linear damper (damper_model 0); at most 30 kN s/m, five times the default: a car damper&apos;s is 1 to 10 kN s/m, and 40 to 100 kN s/m at the longer steps made the explicit multibody step fail its projection">
      <Real unit="N.s/m" start="5960.0" min="0.0" max="30000.0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="tyre_stiffness_front" valueReference="1010" causality="parameter" variability="fixed"
        description="Vertical stiffness of each front tyre">
      <Real unit="N/m" start="250000.0" min="10000.0" max="2000000.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="tyre_damping_front" valueReference="1011" causality="parameter" variability="fixed"
        description="Vertical damping of each front tyre">
      <Real unit="N.s/m" start="150.0" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="tyre_free_radius_front" valueReference="1012" causality="parameter" variability="fixed"
        description="Free radius of each front tyre (wheel centre to post at zero load)">
      <Real unit="m" start="0.32996335" min="0.2" max="0.5"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="tyre_horizontal_stiffness_front" valueReference="1013" causality="parameter" variability="fixed"
        description="Horizontal (x and y) stiffness that holds each front wheel centre on the rig; at most 1 MN/m, ten times the default and several times a tyre&apos;s lateral stiffness (0.1 to 0.3 MN/m): with 9 to 10 MN/m, heavy wheels and a light body the rig&apos;s horizontal springs drove corner accelerations of 55 to 1500 m/s^2">
      <Real unit="N/m" start="100000.0" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="tyre_horizontal_damping_front" valueReference="1014" causality="parameter" variability="fixed"
        description="Horizontal damping of each front wheel on the rig">
      <Real unit="N.s/m" start="1000.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="anti_roll_bar_front" valueReference="1015" causality="parameter" variability="fixed"
        description="Rate of the front anti-roll bar at the wheels in opposite-phase travel">
      <Real unit="N/m" start="15000.0" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="lower_arm_mass_rear" valueReference="1016" causality="parameter" variability="fixed"
        description="Mass of each rear lower arm">
      <Real unit="kg" start="5.0" min="0.1" max="100.0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="upper_arm_mass_rear" valueReference="1017" causality="parameter" variability="fixed"
        description="Mass of each rear upper arm">
      <Real unit="kg" start="3.0" min="0.1" max="100.0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="knuckle_mass_rear" valueReference="1018" causality="parameter" variability="fixed"
        description="Mass of each rear knuckle with its wheel (tyre, rim, hub and brake); 10 to 150 kg (the heaviest SUVs&apos; are below 100 kg; wheels of 144 to 390 kg under a 241 to 2010 kg body ran to corner accelerations of 55 to 1500 m/s^2); at least 10 kg: a car's wheel and knuckle weigh 20 to 50 kg (the default 37 kg), and a lighter one on the stiffest tyre (2 MN/m) and damper has wheel modes the explicit 1 ms multibody step does not integrate stably (designs with 1.7 kg knuckles ran unstable: body accelerations of 8e4 m/s^2, steps 31 times slower, or a failed projection)">
      <Real unit="kg" start="37.0" min="10.0" max="150.0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="spring_stiffness_rear" valueReference="1019" causality="parameter" variability="fixed"
        description="Stiffness of each rear coil spring (along S1-S4)">
      <Real unit="N/m" start="66800.0" min="1000.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="spring_free_length_rear" valueReference="1020" causality="parameter" variability="fixed"
        description="Free length of each rear coil spring; with the default the design position is the static equilibrium at the design load">
      <Real unit="m" start="0.538018746" min="0.3" max="1.0"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="damping_rear" valueReference="1021" causality="parameter" variability="fixed"
        description="Coefficient of each rear linear damper (damper_model 0); at most 30 kN s/m (see damping_front)">
      <Real unit="N.s/m" start="5250.0" min="0.0" max="30000.0"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="tyre_stiffness_rear" valueReference="1022" causality="parameter" variability="fixed"
        description="Vertical stiffness of each rear tyre">
      <Real unit="N/m" start="250000.0" min="10000.0" max="2000000.0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="tyre_damping_rear" valueReference="1023" causality="parameter" variability="fixed"
        description="Vertical damping of each rear tyre">
      <Real unit="N.s/m" start="150.0" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="tyre_free_radius_rear" valueReference="1024" causality="parameter" variability="fixed"
        description="Free radius of each rear tyre (wheel centre to post at zero load)">
      <Real unit="m" start="0.32633365" min="0.2" max="0.5"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="tyre_horizontal_stiffness_rear" valueReference="1025" causality="parameter" variability="fixed"
        description="Horizontal (x and y) stiffness that holds each rear wheel centre on the rig; at most 1 MN/m, ten times the default and several times a tyre&apos;s lateral stiffness (0.1 to 0.3 MN/m): with 9 to 10 MN/m, heavy wheels and a light body the rig&apos;s horizontal springs drove corner accelerations of 55 to 1500 m/s^2">
      <Real unit="N/m" start="100000.0" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="tyre_horizontal_damping_rear" valueReference="1026" causality="parameter" variability="fixed"
        description="Horizontal damping of each rear wheel on the rig">
      <Real unit="N.s/m" start="1000.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="anti_roll_bar_rear" valueReference="1027" causality="parameter" variability="fixed"
        description="Rate of the rear anti-roll bar at the wheels in opposite-phase travel">
      <Real unit="N/m" start="8000.0" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="map_knee_force_soft" valueReference="1028" causality="parameter" variability="fixed"
        description="Knee force of the CVSA map at the softest current (rebound) (also the controller's inverse model); at most 10 kN: a production CVSA damper&apos;s knee forces are 0.2 to 6 kN; with 20 to 44 kN knees at 1 to 20 mm/s (up to 130 kN in compression) the damper acts as a dry friction that locks the suspension and the corner accelerations reached 150 to 230 m/s^2">
      <Real unit="N" start="400.0" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="map_knee_force_hard" valueReference="1029" causality="parameter" variability="fixed"
        description="Knee force of the CVSA map at the hardest current (rebound) (also the controller's inverse model); at most 10 kN (see map_knee_force_soft)">
      <Real unit="N" start="3000.0" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="map_slope_soft" valueReference="1030" causality="parameter" variability="fixed"
        description="High-speed slope of the CVSA map at the softest current (also the controller's inverse model); at most 30 kN s/m, five times a stiff car damper&apos;s (a car&apos;s 0.5 to 6 kN s/m)">
      <Real unit="N.s/m" start="800.0" min="1.0" max="30000.0"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="map_slope_hard" valueReference="1031" causality="parameter" variability="fixed"
        description="High-speed slope of the CVSA map at the hardest current (also the controller's inverse model); at most 30 kN s/m (see map_slope_soft)">
      <Real unit="N.s/m" start="3000.0" min="1.0" max="30000.0"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="map_knee_velocity" valueReference="1032" causality="parameter" variability="fixed"
        description="Knee velocity of the CVSA map (also the controller's inverse model); 0.01 to 1 m/s (a CVSA valve&apos;s knee lies at 0.05 to 0.3 m/s; below 10 mm/s the knee force acts as a dry friction, see map_knee_force_soft)">
      <Real unit="m/s" start="0.1" min="0.01" max="1.0"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="map_compression_ratio" valueReference="1033" causality="parameter" variability="fixed"
        description="Compression force of the CVSA map relative to rebound (also the controller's inverse model); 0.2 to 3 (car dampers&apos; compression forces are 0.3 to 1 times their rebound forces)">
      <Real unit="1" start="0.5" min="0.2" max="3.0"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="hydraulic_gas_pressure" valueReference="1034" causality="parameter" variability="fixed"
        description="Gas pressure of the hydraulic dampers' reservoirs at the design length (damper_model 2)">
      <Real unit="Pa" start="500000.0" min="150000.0" max="5000000.0"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="hydraulic_bulk_modulus" valueReference="1035" causality="parameter" variability="fixed"
        description="Effective bulk modulus of the oil (damper_model 2)">
      <Real unit="Pa" start="1200000000.0" min="100000000.0" max="3000000000.0"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="hydraulic_friction" valueReference="1036" causality="parameter" variability="fixed"
        description="Seal friction of the hydraulic dampers (damper_model 2); at most 100 N, what the seals and guide of a passenger-car damper carry (20 to 100 N); the valves, calibrated to give the map's force less the friction, cannot take up a friction whose slope F / (0.02 m/s) at rest exceeds the map's (with the default map, the compression side's 2400 N s/m: 48 N), and such a design is refused naming the seal friction">
      <Real unit="N" start="30.0" min="0.0" max="100.0"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="valve_time_constant" valueReference="1100" causality="parameter" variability="fixed"
        description="First-order lag of the four valve currents (0: none; a positive value gives each damper a lag state)">
      <Real unit="s" start="0.0" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="max_step" valueReference="1101" causality="parameter" variability="fixed"
        description="Largest internal step of the multibody integration; a communication step is split into equal substeps no longer than this, at most 100000 of them (a longer communication step is refused with fmi2Error); at least 0.2 ms, five times finer than the 1 ms default: finer steps only multiply the computing time (each run of the parameter-space sweep must stay within ten times the default run); at most 2 ms: the explicit stages of a longer step are unstable for the stiffer tyres, springs and dampers of the declared ranges (with 5 to 10 ms steps and 40 to 100 kN s/m dampers the constraint projection failed within the first 30 ms)">
      <Real unit="s" start="0.001" min="0.0002" max="0.002"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="speed" valueReference="1102" causality="parameter" variability="fixed"
        description="Vehicle speed at which the road is seen (white noise corner 2 pi 0.011 speed; ISO time scale and rear delay)">
      <Real unit="m/s" start="20.0" min="0.1" max="100.0"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="road_amplitude" valueReference="1103" causality="parameter" variability="fixed"
        description="Road type 0: the largest |z| of the four posts after scaling (the paper: at most 4.2 cm); 0: not scaled">
      <Real unit="m" start="0.042" min="0.0" max="0.2"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="wheelbase" valueReference="1104" causality="parameter" variability="fixed"
        description="Road type 1: the rear wheels see the front track delayed by wheelbase / speed">
      <Real unit="m" start="2.843" min="0.0" max="20.0"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="run_length" valueReference="1105" causality="parameter" variability="fixed"
        description="Road type 0: length of the generated run from the start time; after it the posts settle">
      <Real unit="s" start="12.0" min="0.001" max="3600.0"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="noise_interval" valueReference="1106" causality="parameter" variability="fixed"
        description="Road type 0: sample interval of the white noise">
      <Real unit="s" start="0.001" min="1e-05" max="1.0"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="rig_cutoff" valueReference="1107" causality="parameter" variability="fixed"
        description="Road type 0: -3 dB frequency of the rig low-pass that makes the height and its rate continuous">
      <Real unit="Hz" start="20.0" min="0.1" max="1000.0"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="K_heave" valueReference="1108" causality="parameter" variability="tunable"
        description="Heave skyhook gain of the controller (force per modal velocity)">
      <Real unit="N.s/m" start="13000.0" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="K_pitch" valueReference="1109" causality="parameter" variability="tunable"
        description="Pitch skyhook gain of the controller">
      <Real unit="N.m.s/rad" start="24000.0" min="0.0" max="10000000.0"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="K_roll" valueReference="1110" causality="parameter" variability="tunable"
        description="Roll skyhook gain of the controller">
      <Real unit="N.m.s/rad" start="7400.0" min="0.0" max="10000000.0"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="f_cut" valueReference="1111" causality="parameter" variability="tunable"
        description="Cut frequency of the controller's leaky integrators">
      <Real unit="Hz" start="0.25" min="0.01" max="10.0"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="K_pitch_p" valueReference="1112" causality="parameter" variability="tunable"
        description="Proportional pitch-acceleration gain of the controller">
      <Real unit="N.m.s2/rad" start="0.0" min="-1000000.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="i_bias" valueReference="1113" causality="parameter" variability="tunable"
        description="Current the controller adds to every command before saturation">
      <Real unit="A" start="0.1" min="-1.3" max="1.3"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="i_passive" valueReference="1114" causality="parameter" variability="tunable"
        description="Constant valve current of controller_mode 0 (the car without controller)">
      <Real unit="A" start="0.75" min="0.3" max="1.6"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="v_eps" valueReference="1115" causality="parameter" variability="tunable"
        description="Regularisation of the inverse damper model near zero rattle velocity">
      <Real unit="m/s" start="0.01" min="0.0001" max="1.0"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="damper_model" valueReference="2000" causality="parameter" variability="fixed"
        description="Damper physics of all four dampers: 0 linear (damping_front, damping_rear), 1 the quasi-static CVSA map g(i, v) (default), 2 the two-chamber hydraulic CVSA damper (its stiff chamber states integrated implicitly inside each step)">
      <Integer start="1" min="0" max="2"/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="road_type" valueReference="2001" causality="parameter" variability="fixed"
        description="0: the paper's filtered white noise, independent per wheel, scaled to road_amplitude; 1: an ISO 8608 road of class road_class at speed, left and right tracks independent, rear = front delayed by wheelbase/speed">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="road_class" valueReference="2002" causality="parameter" variability="fixed"
        description="ISO 8608 class 0..7 = A..H (type 0 uses it only when road_amplitude = 0)">
      <Integer start="2" min="0" max="7"/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="road_seed" valueReference="2003" causality="parameter" variability="fixed"
        description="Seed of the random road; each wheel (type 0) and each track (type 1) draws from its own stream of it">
      <Integer start="1" min="0" max="2147483647"/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="harmonics" valueReference="2004" causality="parameter" variability="fixed"
        description="Road type 1: number of harmonics per track; at most 5000: each of the four posts sums every harmonic at every step, so the run time grows with their number (1000 cost about as many instructions per step as the rest of the car, 0.5M), and 1000 already give the class PSD's RMS within 0.3 %">
      <Integer start="1000" min="1" max="5000"/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="controller_mode" valueReference="2005" causality="parameter" variability="tunable"
        description="0: passive, every valve at i_passive (the car without controller); 1: the semi-active controller (default, the standard controller)">
      <Integer start="1" min="0" max="1"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1"/>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
