<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="FourPosterRoad"
  guid="{b7d41e6a-2c93-4f05-8a1b-6e5c0f9d3a27}"
  description="Road signals of a four-poster rig for the semi-active car of &quot;Optimization of mechatronic systems: application to a modern car equipped with a semi-active suspension&quot;: the heights and rates of the four wheel posts. Type 0 is the paper's filtered stochastic white noise, different for each wheel, scaled so that its largest |z| is road_amplitude (4.2 cm in the paper); type 1 is an ISO 8608 road of a class A..H at a speed. The road starts flat and at rest at the start time."
  author="suspension-fmu developers"
  version="0.1.0"
  license="MIT"
  generationTool="suspension-fmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="FourPosterRoad"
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
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Calls of the FMI functions that change the instance's state"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard"/>
    <Category name="logStatusError" description="Messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal"/>
    <Category name="logStatusPending" description="Messages with status fmi2Pending"/>
    <Category name="logAll" description="All messages"/>
    <Category name="logModel" description="Model-specific diagnostics (the generated road)"/>
  </LogCategories>

  <DefaultExperiment startTime="0.0" stopTime="12.0" stepSize="0.001"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="z_road_FL" valueReference="1" causality="output" variability="continuous" initial="calculated"
        description="Height of the front left wheel post (road height under the front left wheel)">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="z_road_FR" valueReference="2" causality="output" variability="continuous" initial="calculated"
        description="Height of the front right wheel post (road height under the front right wheel)">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="z_road_RL" valueReference="3" causality="output" variability="continuous" initial="calculated"
        description="Height of the rear left wheel post (road height under the rear left wheel)">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="z_road_RR" valueReference="4" causality="output" variability="continuous" initial="calculated"
        description="Height of the rear right wheel post (road height under the rear right wheel)">
      <Real unit="m" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="dz_road_FL" valueReference="5" causality="output" variability="continuous" initial="calculated"
        description="Rate of the front left wheel post height, d/dt z_road_FL (continuous in time)">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="dz_road_FR" valueReference="6" causality="output" variability="continuous" initial="calculated"
        description="Rate of the front right wheel post height, d/dt z_road_FR (continuous in time)">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="dz_road_RL" valueReference="7" causality="output" variability="continuous" initial="calculated"
        description="Rate of the rear left wheel post height, d/dt z_road_RL (continuous in time)">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="dz_road_RR" valueReference="8" causality="output" variability="continuous" initial="calculated"
        description="Rate of the rear right wheel post height, d/dt z_road_RR (continuous in time)">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="road_type" valueReference="200" causality="parameter" variability="fixed"
        description="0: the paper's filtered white noise, independent per wheel, scaled to road_amplitude; 1: an ISO 8608 road of class road_class at speed, harmonic superposition, left and right tracks independent, rear wheels = front delayed by wheelbase/speed">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="road_class" valueReference="201" causality="parameter" variability="fixed"
        description="ISO 8608 class 0..7 = A..H, Gd(n0) = 16e-6 m3 * 4^class (A 16, B 64, C 256, ... H 262144 e-6 m3); type 0 uses it only when road_amplitude = 0">
      <Integer start="2" min="0" max="7"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="speed" valueReference="100" causality="parameter" variability="fixed"
        description="Vehicle speed at which the road is seen: corner 2 pi 0.011 speed of the white noise's first-order model, time scale of the ISO road, rear delay wheelbase/speed">
      <Real unit="m/s" start="20.0" min="0.1" max="100.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="road_seed" valueReference="202" causality="parameter" variability="fixed"
        description="Seed of the random road; each wheel (type 0) and each track (type 1) draws from its own stream of it">
      <Integer start="1" min="0" max="2147483647"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="road_amplitude" valueReference="101" causality="parameter" variability="fixed"
        description="Type 0: the largest |z| of the four posts over the signal after scaling (the paper: 'does not exceed 4.2 cm'); 0: not scaled (first-order model at the class's Gd(n0))">
      <Real unit="m" start="0.042" min="0.0" max="1.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="wheelbase" valueReference="102" causality="parameter" variability="fixed"
        description="Front to rear axle distance: the rear wheels' delay on the ISO road (type 1)">
      <Real unit="m" start="2.843" min="0.0" max="20.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="run_length" valueReference="103" causality="parameter" variability="fixed"
        description="Type 0: length of the generated run from the start time (the paper's runs: 12 s); after it the last noise sample is held and the posts settle. A scaled road (road_amplitude above 0) is scaled by its peak over the whole run, one pass at initialization: at most 100000 noise samples per wheel (100 s at 1 ms; longer runs are refused naming the limit); unscaled, the run is generated as time reaches it and has no limit">
      <Real unit="s" start="12.0" min="0.001" max="3600.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="noise_interval" valueReference="104" causality="parameter" variability="fixed"
        description="Type 0: sample interval of the white noise; at least 0.1 ms: a 10 kHz noise already lies two decades above the suspension's modes (wheel hop 10-15 Hz) and a rig's bandwidth, and the road costs one sample per interval (a 12 s run at 10 us generates 100 times the paper's 1 ms samples)">
      <Real unit="s" start="0.001" min="1e-4" max="1.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="rig_cutoff" valueReference="105" causality="parameter" variability="fixed"
        description="Type 0: -3 dB frequency of the rig's critically damped second-order low-pass, which makes the height and its rate continuous">
      <Real unit="Hz" start="20.0" min="0.1" max="1000.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="harmonics" valueReference="203" causality="parameter" variability="fixed"
        description="Type 1: number of harmonics per track over 0.011..2.83 cycles/m; at most 5000: each of the four posts sums every harmonic at every step, so the run time grows with their number (1000 cost about as many instructions per step as the rest of the car, 0.5M), and 1000 already give the class PSD's RMS within 0.3 %">
      <Integer start="1000" min="1" max="5000"/>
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
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
