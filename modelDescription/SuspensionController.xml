<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="SuspensionController"
  guid="{3f6b2d94-7a1e-4c58-b0d3-9e2a41c7f5b8}"
  description="Semi-active suspension controller of &quot;Optimization of mechatronic systems: application to a modern car equipped with a semi-active suspension&quot; (section 5, the model-free structure of Lauwerys et al.): modal transform of the four corner body accelerations into heave, roll and pitch, three leaky integrators (cut frequency), skyhook gains and a proportional pitch gain, corner forces back from the modal demand, and the inverse CVSA damper model (regularised at v = 0) with a current bias. Sampled at the communication step: the currents follow the inputs at the communication point and are held; the integrators advance exactly with the inputs held."
  author="suspension-fmu developers"
  version="0.1.0"
  license="MIT"
  generationTool="suspension-fmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="SuspensionController"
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
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N.m.s2/rad"><BaseUnit kg="1" m="2" rad="-1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Calls of the FMI functions that change the instance's state"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal"/>
    <Category name="logStatusPending" description="Messages with status fmi2Pending"/>
    <Category name="logAll" description="All messages"/>
  </LogCategories>

  <DefaultExperiment startTime="0.0" stopTime="12.0" stepSize="0.001"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="a_body_FL" valueReference="1" causality="input" variability="continuous"
        description="Vertical (global z) acceleration of the body at the front left damper top mount (S1)">
      <Real unit="m/s2" start="0.0" min="-1000.0" max="1000.0" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="a_body_FR" valueReference="2" causality="input" variability="continuous"
        description="Vertical (global z) acceleration of the body at the front right damper top mount (S1)">
      <Real unit="m/s2" start="0.0" min="-1000.0" max="1000.0" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="a_body_RL" valueReference="3" causality="input" variability="continuous"
        description="Vertical (global z) acceleration of the body at the rear left damper top mount (S1)">
      <Real unit="m/s2" start="0.0" min="-1000.0" max="1000.0" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="a_body_RR" valueReference="4" causality="input" variability="continuous"
        description="Vertical (global z) acceleration of the body at the rear right damper top mount (S1)">
      <Real unit="m/s2" start="0.0" min="-1000.0" max="1000.0" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="v_rattle_FL" valueReference="5" causality="input" variability="continuous"
        description="Rattle velocity of the front left damper, d/dt of its length, extension positive">
      <Real unit="m/s" start="0.0" min="-20.0" max="20.0" nominal="0.3"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="v_rattle_FR" valueReference="6" causality="input" variability="continuous"
        description="Rattle velocity of the front right damper, d/dt of its length, extension positive">
      <Real unit="m/s" start="0.0" min="-20.0" max="20.0" nominal="0.3"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="v_rattle_RL" valueReference="7" causality="input" variability="continuous"
        description="Rattle velocity of the rear left damper, d/dt of its length, extension positive">
      <Real unit="m/s" start="0.0" min="-20.0" max="20.0" nominal="0.3"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="v_rattle_RR" valueReference="8" causality="input" variability="continuous"
        description="Rattle velocity of the rear right damper, d/dt of its length, extension positive">
      <Real unit="m/s" start="0.0" min="-20.0" max="20.0" nominal="0.3"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="i_valve_FL" valueReference="9" causality="output" variability="continuous" initial="calculated"
        description="Valve current of the front left CVSA damper, in [current_min, current_max]; computed from the inputs at the communication point and held over the step">
      <Real unit="A" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="i_valve_FR" valueReference="10" causality="output" variability="continuous" initial="calculated"
        description="Valve current of the front right CVSA damper, in [current_min, current_max]; computed from the inputs at the communication point and held over the step">
      <Real unit="A" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="i_valve_RL" valueReference="11" causality="output" variability="continuous" initial="calculated"
        description="Valve current of the rear left CVSA damper, in [current_min, current_max]; computed from the inputs at the communication point and held over the step">
      <Real unit="A" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="i_valve_RR" valueReference="12" causality="output" variability="continuous" initial="calculated"
        description="Valve current of the rear right CVSA damper, in [current_min, current_max]; computed from the inputs at the communication point and held over the step">
      <Real unit="A" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="K_heave" valueReference="100" causality="parameter" variability="tunable"
        description="Heave skyhook gain: modal force F_h = -K_heave v_h (standard value: modal damping ratio 0.5 of the car's 1.26 Hz heave mode)">
      <Real unit="N.s/m" start="13000.0" min="0.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="K_pitch" valueReference="101" causality="parameter" variability="tunable"
        description="Pitch skyhook gain: M_p = -K_pitch v_p - K_pitch_p a_p (standard value: damping ratio 0.5 of the 1.38 Hz pitch mode)">
      <Real unit="N.m.s/rad" start="24000.0" min="0.0" max="10000000.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="K_roll" valueReference="102" causality="parameter" variability="tunable"
        description="Roll skyhook gain: M_r = -K_roll v_r (standard value: damping ratio 0.5 of the 1.95 Hz roll mode)">
      <Real unit="N.m.s/rad" start="7400.0" min="0.0" max="10000000.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="f_cut" valueReference="103" causality="parameter" variability="tunable"
        description="Cut frequency of the three leaky integrators v_m' = a_m - 2 pi f_cut v_m that turn modal accelerations into modal velocities (0: pure integrators)">
      <Real unit="Hz" start="0.25" min="0.0" max="10.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="K_pitch_p" valueReference="104" causality="parameter" variability="tunable"
        description="Proportional pitch gain on the modal pitch acceleration a_p">
      <Real unit="N.m.s2/rad" start="0.0" min="-1000000.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="i_bias" valueReference="105" causality="parameter" variability="tunable"
        description="Current bias added to every commanded current before the saturation (standard value 0.1 A: more wheel-hop damping when the skyhook asks for nothing)">
      <Real unit="A" start="0.1" min="-2.0" max="2.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="i_passive" valueReference="106" causality="parameter" variability="tunable"
        description="Constant valve current of controller_mode 0 (the car without controller), saturated like every output">
      <Real unit="A" start="0.75" min="0.0" max="2.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="v_eps" valueReference="107" causality="parameter" variability="tunable"
        description="Regularisation of the inverse damper model at v = 0: it uses sign(v) max(|v|, v_eps)">
      <Real unit="m/s" start="0.01" min="1e-6" max="1.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="knee_force_soft" valueReference="110" causality="parameter" variability="tunable"
        description="Damper map used by the inverse model: knee force F_k0 of the rebound curve at current_min">
      <Real unit="N" start="400.0" min="0.0" max="50000.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="knee_force_hard" valueReference="111" causality="parameter" variability="tunable"
        description="Damper map: knee force F_k1 of the rebound curve at current_max">
      <Real unit="N" start="3000.0" min="0.0" max="50000.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="slope_soft" valueReference="112" causality="parameter" variability="tunable"
        description="Damper map: high-speed slope c_h0 at current_min">
      <Real unit="N.s/m" start="800.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="slope_hard" valueReference="113" causality="parameter" variability="tunable"
        description="Damper map: high-speed slope c_h1 at current_max">
      <Real unit="N.s/m" start="3000.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="knee_velocity" valueReference="114" causality="parameter" variability="tunable"
        description="Damper map: knee velocity v_k of the tanh blow-off shape">
      <Real unit="m/s" start="0.1" min="0.001" max="10.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="compression_ratio" valueReference="115" causality="parameter" variability="tunable"
        description="Damper map: compression/rebound force ratio kappa_c">
      <Real unit="1" start="0.5" min="0.01" max="10.0"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="current_min" valueReference="116" causality="parameter" variability="fixed"
        description="Least restrictive valve current i- (soft); the floor of every output and the command where the damper cannot realise the request">
      <Real unit="A" start="0.3" min="0.0" max="2.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="current_max" valueReference="117" causality="parameter" variability="fixed"
        description="Most restrictive valve current i+ (hard); the ceiling of every output">
      <Real unit="A" start="1.6" min="0.0" max="2.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="x_FL" valueReference="120" causality="parameter" variability="fixed"
        description="Forward position of the front left damper top mount relative to the body centre of gravity (modal transform rows [1, y, -x])">
      <Real unit="m" start="1.271643072" min="-20.0" max="20.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="x_FR" valueReference="121" causality="parameter" variability="fixed"
        description="Forward position of the front right damper top mount relative to the body centre of gravity (modal transform rows [1, y, -x])">
      <Real unit="m" start="1.271643072" min="-20.0" max="20.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="x_RL" valueReference="122" causality="parameter" variability="fixed"
        description="Forward position of the rear left damper top mount relative to the body centre of gravity (modal transform rows [1, y, -x])">
      <Real unit="m" start="-1.571356928" min="-20.0" max="20.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="x_RR" valueReference="123" causality="parameter" variability="fixed"
        description="Forward position of the rear right damper top mount relative to the body centre of gravity (modal transform rows [1, y, -x])">
      <Real unit="m" start="-1.571356928" min="-20.0" max="20.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="y_FL" valueReference="124" causality="parameter" variability="fixed"
        description="Leftward position of the front left damper top mount relative to the body centre of gravity">
      <Real unit="m" start="0.53" min="-10.0" max="10.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="y_FR" valueReference="125" causality="parameter" variability="fixed"
        description="Leftward position of the front right damper top mount relative to the body centre of gravity">
      <Real unit="m" start="-0.53" min="-10.0" max="10.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="y_RL" valueReference="126" causality="parameter" variability="fixed"
        description="Leftward position of the rear left damper top mount relative to the body centre of gravity">
      <Real unit="m" start="0.54" min="-10.0" max="10.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="y_RR" valueReference="127" causality="parameter" variability="fixed"
        description="Leftward position of the rear right damper top mount relative to the body centre of gravity">
      <Real unit="m" start="-0.54" min="-10.0" max="10.0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="controller_mode" valueReference="200" causality="parameter" variability="tunable"
        description="0: passive, every valve at i_passive (the car without controller); 1: the semi-active controller">
      <Integer start="1" min="0" max="1"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="9" dependencies="1 2 3 4 5" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="1 2 3 4 6" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="11" dependencies="1 2 3 4 7" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="1 2 3 4 8" dependenciesKind="dependent dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9" dependencies="1 2 3 4 5 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37"/>
      <Unknown index="10" dependencies="1 2 3 4 6 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37"/>
      <Unknown index="11" dependencies="1 2 3 4 7 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37"/>
      <Unknown index="12" dependencies="1 2 3 4 8 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
