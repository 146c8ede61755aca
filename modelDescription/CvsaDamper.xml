<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="CvsaDamper"
  guid="{8c4e3a2b-5d1f-4c6e-9a7b-0f2d4e6a8c10}"
  description="Quasi-static CVSA semi-active damper: force map g(i, v) with rebound/compression asymmetry, valve current saturated to 0.3..1.6 A, hydraulic end stops, and its closed-form inverse (requested force and rattle velocity to valve current). The damper of Optimization of mechatronic systems: application to a modern car equipped with a semi-active suspension (its Fig. 4); the coefficients are a fit with the shape of production CVSA characteristics."
  author="suspension-fmu developers"
  version="0.1.0"
  license="MIT"
  generationTool="suspension-fmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="CvsaDamper"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="true"/>

  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="A"><BaseUnit A="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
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
    <Category name="logModel" description="Model-specific diagnostics (current saturation, end stops)"/>
  </LogCategories>

  <DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.001"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="rattle_extension" valueReference="1" causality="input" variability="continuous"
        description="Damper extension from its design length, positive in rebound (extension)">
      <Real unit="m" start="0.0" min="-1.0" max="1.0" nominal="0.05"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="rattle_velocity" valueReference="2" causality="input" variability="continuous"
        description="Damper rattle velocity d/dt(extension), positive in rebound">
      <Real unit="m/s" start="0.0" min="-20.0" max="20.0" nominal="0.3"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="current" valueReference="3" causality="input" variability="continuous"
        description="Commanded CVSA valve current; the valve saturates it to [current_min, current_max]">
      <Real unit="A" start="0.3" min="0.0" max="2.0" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="force_request" valueReference="4" causality="input" variability="continuous"
        description="Requested damper force for the inverse model (same sign convention as force)">
      <Real unit="N" start="0.0" min="-100000.0" max="100000.0" nominal="1000.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="force" valueReference="5" causality="output" variability="continuous" initial="calculated"
        description="Damper force resisting the motion: positive (tension) in rebound, negative in compression; includes the end stops, and for the hydraulic model the static gas force on the rod">
      <Real unit="N" nominal="1000.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="current_for_request" valueReference="6" causality="output" variability="continuous" initial="calculated"
        description="Valve current that realises force_request at rattle_velocity (inverse map, regularised near v = 0; current_min when the request is not dissipative)">
      <Real unit="A" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="power_dissipated" valueReference="7" causality="output" variability="continuous" initial="calculated"
        description="Power of the valves, (force - end stops - gas force) * rattle_velocity: never negative for the map; for the hydraulic model the chambers' compliance can make it briefly negative, its integral over a cycle is positive">
      <Real unit="W" nominal="100.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="current_applied" valueReference="8" causality="output" variability="continuous" initial="calculated"
        description="Valve current after saturation to [current_min, current_max]">
      <Real unit="A" nominal="1.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="knee_force_soft" valueReference="100" causality="parameter" variability="tunable"
        description="Knee force F_k0 of the rebound curve at current_min">
      <Real unit="N" start="400.0" min="0.0" max="50000.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="knee_force_hard" valueReference="101" causality="parameter" variability="tunable"
        description="Knee force F_k1 of the rebound curve at current_max">
      <Real unit="N" start="3000.0" min="0.0" max="50000.0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="slope_soft" valueReference="102" causality="parameter" variability="tunable"
        description="High-speed slope c_h0 at current_min">
      <Real unit="N.s/m" start="800.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="slope_hard" valueReference="103" causality="parameter" variability="tunable"
        description="High-speed slope c_h1 at current_max">
      <Real unit="N.s/m" start="3000.0" min="0.0" max="100000.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="knee_velocity" valueReference="104" causality="parameter" variability="tunable"
        description="Knee velocity v_k of the tanh blow-off shape">
      <Real unit="m/s" start="0.1" min="0.001" max="10.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="compression_ratio" valueReference="105" causality="parameter" variability="tunable"
        description="Compression/rebound force ratio kappa_c (the force scale for v &lt; 0)">
      <Real unit="1" start="0.5" min="0.01" max="10.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="current_min" valueReference="106" causality="parameter" variability="fixed"
        description="Least restrictive valve current i- (open valve, soft)">
      <Real unit="A" start="0.3" min="0.0" max="2.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="current_max" valueReference="107" causality="parameter" variability="fixed"
        description="Most restrictive valve current i+ (closed valve, hard)">
      <Real unit="A" start="1.6" min="0.0" max="2.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="velocity_regularisation" valueReference="108" causality="parameter" variability="tunable"
        description="Velocity v_eps below which the inverse model uses sign(v)*v_eps, avoiding the singularity at v = 0">
      <Real unit="m/s" start="0.01" min="1e-6" max="1.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="stroke_rebound" valueReference="109" causality="parameter" variability="tunable"
        description="Extension at which the rebound end stop engages">
      <Real unit="m" start="0.1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="stroke_compression" valueReference="110" causality="parameter" variability="tunable"
        description="Compression (positive number) at which the bump end stop engages">
      <Real unit="m" start="0.1" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="end_stop_stiffness" valueReference="111" causality="parameter" variability="tunable"
        description="Stiffness of the end stops beyond the stroke limits">
      <Real unit="N/m" start="500000.0" min="0.0" max="1e9"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="damper_model" valueReference="200" causality="parameter" variability="fixed"
        description="Damper physics: 1 the quasi-static map (default); 2 the two-chamber hydraulic damper (rebound and compression chambers, gas reservoir, valves calibrated to the map), whose chamber pressures follow the stroke x + v (t - t_k) inside each step, integrated implicitly">
      <Integer start="1" min="1" max="2"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="p_rebound" valueReference="9" causality="output" variability="continuous" initial="calculated"
        description="Rebound chamber pressure of the hydraulic model (damper_model 2); 0 for the map">
      <Real unit="Pa" nominal="1e6"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="p_compression" valueReference="10" causality="output" variability="continuous" initial="calculated"
        description="Compression chamber pressure of the hydraulic model (damper_model 2); 0 for the map">
      <Real unit="Pa" nominal="1e6"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies="1 2 3" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="6" dependencies="2 4" dependenciesKind="dependent dependent"/>
      <Unknown index="7" dependencies="2 3" dependenciesKind="dependent dependent"/>
      <Unknown index="8" dependencies="3" dependenciesKind="dependent"/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5" dependencies="1 2 3 9 10 11 12 13 14 15 16 18 19 20"/>
      <Unknown index="6" dependencies="2 4 9 10 11 12 13 14 15 16 17"/>
      <Unknown index="7" dependencies="2 3 9 10 11 12 13 14 15 16"/>
      <Unknown index="8" dependencies="3 15 16"/>
      <Unknown index="22" dependencies="1"/>
      <Unknown index="23" dependencies="1"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
