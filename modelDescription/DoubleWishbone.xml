<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="DoubleWishbone"
  guid="{3b7f2d9e-8a41-4c55-b1e6-5d0c9f7a2e31}"
  description="The 3D double A-arm quarter car of Optimization Process for Ride Quality of a Nonlinear Suspension Model Based on Newton-Euler's Augmented Formulation, in that formulation: chassis quarter on a vertical translational joint, upper arm (revolute at c), knuckle and wheel (spherical at b and d), lower arm (revolute or the paper's cylindrical joint at a), coil spring and damper S1-S4 and a vertical tyre on the road point A. The damper is linear (Ns, the default) or the semi-active CVSA damper of Optimization of mechatronic systems: application to a modern car equipped with a semi-active suspension, as its quasi-static map or its two-chamber hydraulic model (damper_model), driven by the valve current i_valve. Starts in the static equilibrium of the current parameters."
  author="suspension-fmu developers"
  version="0.1.0"
  license="MIT"
  generationTool="suspension-fmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="DoubleWishbone"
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
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Calls of the FMI functions that change the instance's state"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal"/>
    <Category name="logStatusPending" description="Messages with status fmi2Pending"/>
    <Category name="logAll" description="All messages"/>
    <Category name="logModel" description="Model diagnostics: static equilibrium, constraint drift, tyre lift-off"/>
  </LogCategories>

  <DefaultExperiment startTime="0.0" stopTime="2.0" stepSize="0.001"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="z_road" valueReference="1" causality="input" variability="continuous"
        description="Road height under the tyre (road point A), relative to the design road level">
      <Real unit="m" start="0.0" min="-0.5" max="0.5"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="dz_road" valueReference="2" causality="input" variability="continuous"
        description="Time derivative of z_road; within a communication step the road follows z_road + dz_road (t - t_k) + c (t - t_k)^2 / 2, with the curvature c estimated from dz_road at this and the two previous communication points">
      <Real unit="m/s" start="0.0" min="-20.0" max="20.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="z1" valueReference="10" causality="output" variability="continuous" initial="calculated"
        description="Sprung mass (chassis quarter) CoG height">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="v1" valueReference="11" causality="output" variability="continuous" initial="calculated"
        description="Sprung mass vertical velocity">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="a1" valueReference="12" causality="output" variability="continuous" initial="calculated"
        description="Sprung mass vertical acceleration">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="z_wheel" valueReference="13" causality="output" variability="continuous" initial="calculated"
        description="Wheel centre W height">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="spring_length" valueReference="14" causality="output" variability="continuous" initial="calculated"
        description="Length of the spring-damper S1-S4">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="spring_force" valueReference="15" causality="output" variability="continuous" initial="calculated"
        description="Coil spring tension along S1-S4 (negative in compression); the damper force is damper_force">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="tyre_force" valueReference="16" causality="output" variability="continuous" initial="calculated"
        description="Vertical tyre force on the wheel, upward positive (4537.125 N at rest with the design parameters)">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="travel" valueReference="17" causality="output" variability="continuous" initial="calculated"
        description="Suspension travel: wheel centre height relative to the sprung mass, minus its design value (positive in bump/compression)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="constraint_violation" valueReference="18" causality="output" variability="continuous" initial="calculated"
        description="Norm of the position constraint violation |Phi(q)|">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="velocity_violation" valueReference="19" causality="output" variability="continuous" initial="calculated"
        description="Norm of the velocity constraint violation |Phi_q q_dot|">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="reaction_J1_x" valueReference="30" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J1 (translational ground-1) on its second body, global x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="reaction_J1_y" valueReference="31" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J1 (translational ground-1) on its second body, global y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="reaction_J1_z" valueReference="32" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J1 (translational ground-1) on its second body, global z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="reaction_J2_x" valueReference="33" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J2 (revolute 1-2 at c) on its second body, global x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="reaction_J2_y" valueReference="34" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J2 (revolute 1-2 at c) on its second body, global y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="reaction_J2_z" valueReference="35" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J2 (revolute 1-2 at c) on its second body, global z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="reaction_J3_x" valueReference="36" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J3 (spherical 2-3 at b) on its second body, global x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="reaction_J3_y" valueReference="37" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J3 (spherical 2-3 at b) on its second body, global y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="reaction_J3_z" valueReference="38" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J3 (spherical 2-3 at b) on its second body, global z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="reaction_J4_x" valueReference="39" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J4 (spherical 3-4 at d) on its second body, global x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="reaction_J4_y" valueReference="40" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J4 (spherical 3-4 at d) on its second body, global y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="reaction_J4_z" valueReference="41" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J4 (spherical 3-4 at d) on its second body, global z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="reaction_J5_x" valueReference="42" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J5 (joint 4-1 at a (revolute or cylindrical)) on its second body, global x">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="reaction_J5_y" valueReference="43" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J5 (joint 4-1 at a (revolute or cylindrical)) on its second body, global y">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="reaction_J5_z" valueReference="44" causality="output" variability="continuous" initial="calculated"
        description="Reaction force of J5 (joint 4-1 at a (revolute or cylindrical)) on its second body, global z">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="m1" valueReference="100" causality="parameter" variability="fixed"
        description="Mass of body 1, chassis quarter; 25 to 1500 kg, a quarter of the lightest to the heaviest vehicles the car FMUs accept (far heavier designs put the static equilibrium beyond the suspension's travel, or at the linkage's dead point, and initialization fails naming that)">
      <Real unit="kg" start="420.0" min="25.0" max="1500.0"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="m2" valueReference="101" causality="parameter" variability="fixed"
        description="Mass of body 2, upper arm; at least 0.1 kg, as the car FMUs' arms (a lighter arm adds a vibration mode far above anything the 1 ms step resolves)">
      <Real unit="kg" start="2.0" min="0.1" max="100.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="m3" valueReference="102" causality="parameter" variability="fixed"
        description="Mass of body 3, knuckle and wheel; at least 1 kg, as the car FMUs' knuckles (no wheel is lighter)">
      <Real unit="kg" start="36.0" min="1.0" max="500.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="m4" valueReference="103" causality="parameter" variability="fixed"
        description="Mass of body 4, lower arm; at least 0.1 kg, as the car FMUs' arms (a lighter arm adds a vibration mode far above anything the 1 ms step resolves)">
      <Real unit="kg" start="4.5" min="0.1" max="100.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="Ks" valueReference="104" causality="parameter" variability="fixed"
        description="Spring stiffness; 1 kN/m to 1 MN/m, the range of the car FMUs' springs (passenger-car springs are 10 to 200 kN/m; a softer spring cannot carry the chassis within the travel)">
      <Real unit="N/m" start="72000.0" min="1000.0" max="1000000.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="Ns" valueReference="105" causality="parameter" variability="fixed"
        description="Coefficient of the linear damper (damper_model 0); at most 100 kN.s/m, the car FMUs' range (passenger-car dampers are 1 to 10 kN.s/m; beyond it the damper locks the suspension)">
      <Real unit="N.s/m" start="5800.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="Kt" valueReference="106" causality="parameter" variability="fixed"
        description="Tyre vertical stiffness; 10 kN/m to 2 MN/m, the car FMUs' range (pneumatic tyres are 100 to 400 kN/m; a softer bilateral tyre would sink the car by metres into the road; a stiffer one, with the light bodies the ranges allow, puts the static force balance below the equilibrium's rounding floor)">
      <Real unit="N/m" start="250000.0" min="10000.0" max="2000000.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="Nt" valueReference="107" causality="parameter" variability="fixed"
        description="Tyre vertical damping; at most 10 kN.s/m, the car FMUs' range (tyres are 50 to 500 N.s/m)">
      <Real unit="N.s/m" start="150.0" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="Ls0" valueReference="108" causality="parameter" variability="fixed"
        description="Free length of the spring, 0.3 to 1 m (the spring is 0.453 m long at the design position; a spring outside this range cannot be fitted between S1 and S4 with the car in its travel)">
      <Real unit="m" start="0.5419536576057864" min="0.3" max="1.0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="max_step" valueReference="109" causality="parameter" variability="fixed"
        description="Largest internal integration step; a communication step is split into equal substeps no longer than this, at most 100000 of them (a longer communication step is refused with fmi2Error); at least 0.5 ms: the 1 ms default is converged to a fraction of the validation tolerance, and smaller steps only multiply the computing time (0.27 ms, four substeps per 1 ms step, made a hydraulic-damper run 8 to 13 times its default run)">
      <Real unit="s" start="0.001" min="0.0005" max="0.1"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="joint_a" valueReference="200" causality="parameter" variability="fixed"
        description="Joint at a between lower arm and chassis: 0 revolute (default, stable), 1 cylindrical (the paper's table: the lower arm may also slide along its pivot axis, which leaves the out-of-plane motion statically unstable)">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="tyre_liftoff" valueReference="300" causality="parameter" variability="fixed"
        description="true: the tyre force is max(0, ...) (the wheel can leave the road); false: bilateral tyre as in the reference runs">
      <Boolean start="false"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="i_valve" valueReference="3" causality="input" variability="continuous"
        description="Valve current of the CVSA damper (damper_model 1 and 2), held over the communication step; saturated to the map's range">
      <Real unit="A" start="1.0" min="0.3" max="1.6"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="damper_force" valueReference="20" causality="output" variability="continuous" initial="calculated"
        description="Damper force along S1-S4, tension positive (it resists extension); for the hydraulic model the rod force including the static gas force">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="p_rebound" valueReference="21" causality="output" variability="continuous" initial="calculated"
        description="Rebound chamber pressure of the hydraulic damper (damper_model 2); 0 for the other models">
      <Real unit="Pa"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="p_compression" valueReference="22" causality="output" variability="continuous" initial="calculated"
        description="Compression chamber pressure of the hydraulic damper (damper_model 2); 0 for the other models">
      <Real unit="Pa"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="damper_model" valueReference="201" causality="parameter" variability="fixed"
        description="Damper physics: 0 linear damper with Ns (default), 1 quasi-static CVSA map g(i_valve, v), 2 two-chamber hydraulic CVSA damper (chamber pressures integrated implicitly inside each step)">
      <Integer start="0" min="0" max="2"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="14" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="15" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="16" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="17" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="18" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="19" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="20" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="21" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="22" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="23" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="24" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="25" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="26" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="27" dependencies="1 2 40" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="41" dependencies="40" dependenciesKind="dependent"/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
