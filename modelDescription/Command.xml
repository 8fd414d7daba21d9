<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Command"
  guid="{7d3f5a91-2c4e-4b8a-9e61-0f5c2a8d4b31}"
  description="Reference generator of the tracking loop: a step-and-hold profile of up to 8 segments (time, v, h), shaped by rate limits (sim::command, issue 12)"
  author="waverider"
  version="0.1.0"
  copyright="waverider contributors"
  license="MIT OR Apache-2.0"
  generationTool="waverider (hand-reviewed modelDescription)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
<ModelExchange
  modelIdentifier="Command"
  completedIntegratorStepNotNeeded="true"
  canNotUseMemoryManagementFunctions="true"
  canGetAndSetFMUstate="true"
  canSerializeFMUstate="true"
  providesDirectionalDerivative="false"/>
<CoSimulation
  modelIdentifier="Command"
  canHandleVariableCommunicationStepSize="true"
  canNotUseMemoryManagementFunctions="true"
  canGetAndSetFMUstate="true"
  canSerializeFMUstate="true"
  providesDirectionalDerivative="false"/>
<UnitDefinitions>
  <Unit name="m">
    <BaseUnit m="1"/>
  </Unit>
  <Unit name="m/s">
    <BaseUnit m="1" s="-1"/>
  </Unit>
  <Unit name="m/s2">
    <BaseUnit m="1" s="-2"/>
  </Unit>
  <Unit name="s">
    <BaseUnit s="1"/>
  </Unit>
</UnitDefinitions>
<LogCategories>
  <Category name="logEvents" description="initialization, trim and design results"/>
  <Category name="logStatusWarning" description="warnings"/>
  <Category name="logStatusDiscard" description="steps the model cannot complete"/>
  <Category name="logStatusError" description="errors"/>
  <Category name="logStatusFatal" description="caught panics"/>
  <Category name="logFmiCalls" description="every fmi2 call"/>
</LogCategories>
<DefaultExperiment startTime="0.0" stopTime="200.0" stepSize="0.005"/>
<ModelVariables>
  <ScalarVariable name="v_ref" valueReference="0" causality="output" variability="continuous" initial="calculated" description="shaped speed reference: moves toward the target in force at most at rate_v (sim::command)">
    <Real unit="m/s"/>
  </ScalarVariable>
  <ScalarVariable name="h_ref" valueReference="1" causality="output" variability="continuous" initial="calculated" description="shaped altitude reference: moves toward the target in force at most at rate_h (sim::command)">
    <Real unit="m"/>
  </ScalarVariable>
  <ScalarVariable name="v0" valueReference="100" causality="parameter" variability="fixed" initial="exact" description="speed reference at t = 0 and target before the first segment (default: the flexible trim at Ma 8 / 26 km)">
    <Real unit="m/s" min="0.0" start="2392.4506271395016"/>
  </ScalarVariable>
  <ScalarVariable name="h0" valueReference="101" causality="parameter" variability="fixed" initial="exact" description="altitude reference at t = 0 and target before the first segment">
    <Real unit="m" start="26000.0"/>
  </ScalarVariable>
  <ScalarVariable name="rate_v" valueReference="102" causality="parameter" variability="fixed" initial="exact" description="shaping: largest |dv_ref/dt|">
    <Real unit="m/s2" min="0.0" start="2.0"/>
  </ScalarVariable>
  <ScalarVariable name="rate_h" valueReference="103" causality="parameter" variability="fixed" initial="exact" description="shaping: largest |dh_ref/dt|">
    <Real unit="m/s" min="0.0" start="20.0"/>
  </ScalarVariable>
  <ScalarVariable name="time_1" valueReference="110" causality="parameter" variability="fixed" initial="exact" description="segment 1: from this time on the targets are v_1, h_1 (used when segments &gt;= 1; times of the used segments must not decrease)">
    <Real unit="s" min="0.0" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="time_2" valueReference="111" causality="parameter" variability="fixed" initial="exact" description="segment 2: from this time on the targets are v_2, h_2 (used when segments &gt;= 2; times of the used segments must not decrease)">
    <Real unit="s" min="0.0" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="time_3" valueReference="112" causality="parameter" variability="fixed" initial="exact" description="segment 3: from this time on the targets are v_3, h_3 (used when segments &gt;= 3; times of the used segments must not decrease)">
    <Real unit="s" min="0.0" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="time_4" valueReference="113" causality="parameter" variability="fixed" initial="exact" description="segment 4: from this time on the targets are v_4, h_4 (used when segments &gt;= 4; times of the used segments must not decrease)">
    <Real unit="s" min="0.0" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="time_5" valueReference="114" causality="parameter" variability="fixed" initial="exact" description="segment 5: from this time on the targets are v_5, h_5 (used when segments &gt;= 5; times of the used segments must not decrease)">
    <Real unit="s" min="0.0" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="time_6" valueReference="115" causality="parameter" variability="fixed" initial="exact" description="segment 6: from this time on the targets are v_6, h_6 (used when segments &gt;= 6; times of the used segments must not decrease)">
    <Real unit="s" min="0.0" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="time_7" valueReference="116" causality="parameter" variability="fixed" initial="exact" description="segment 7: from this time on the targets are v_7, h_7 (used when segments &gt;= 7; times of the used segments must not decrease)">
    <Real unit="s" min="0.0" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="time_8" valueReference="117" causality="parameter" variability="fixed" initial="exact" description="segment 8: from this time on the targets are v_8, h_8 (used when segments &gt;= 8; times of the used segments must not decrease)">
    <Real unit="s" min="0.0" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="v_1" valueReference="120" causality="parameter" variability="fixed" initial="exact" description="segment 1: speed target (absolute)">
    <Real unit="m/s" min="0.0" start="2392.4506271395016"/>
  </ScalarVariable>
  <ScalarVariable name="v_2" valueReference="121" causality="parameter" variability="fixed" initial="exact" description="segment 2: speed target (absolute)">
    <Real unit="m/s" min="0.0" start="2392.4506271395016"/>
  </ScalarVariable>
  <ScalarVariable name="v_3" valueReference="122" causality="parameter" variability="fixed" initial="exact" description="segment 3: speed target (absolute)">
    <Real unit="m/s" min="0.0" start="2392.4506271395016"/>
  </ScalarVariable>
  <ScalarVariable name="v_4" valueReference="123" causality="parameter" variability="fixed" initial="exact" description="segment 4: speed target (absolute)">
    <Real unit="m/s" min="0.0" start="2392.4506271395016"/>
  </ScalarVariable>
  <ScalarVariable name="v_5" valueReference="124" causality="parameter" variability="fixed" initial="exact" description="segment 5: speed target (absolute)">
    <Real unit="m/s" min="0.0" start="2392.4506271395016"/>
  </ScalarVariable>
  <ScalarVariable name="v_6" valueReference="125" causality="parameter" variability="fixed" initial="exact" description="segment 6: speed target (absolute)">
    <Real unit="m/s" min="0.0" start="2392.4506271395016"/>
  </ScalarVariable>
  <ScalarVariable name="v_7" valueReference="126" causality="parameter" variability="fixed" initial="exact" description="segment 7: speed target (absolute)">
    <Real unit="m/s" min="0.0" start="2392.4506271395016"/>
  </ScalarVariable>
  <ScalarVariable name="v_8" valueReference="127" causality="parameter" variability="fixed" initial="exact" description="segment 8: speed target (absolute)">
    <Real unit="m/s" min="0.0" start="2392.4506271395016"/>
  </ScalarVariable>
  <ScalarVariable name="h_1" valueReference="130" causality="parameter" variability="fixed" initial="exact" description="segment 1: altitude target (absolute)">
    <Real unit="m" start="26000.0"/>
  </ScalarVariable>
  <ScalarVariable name="h_2" valueReference="131" causality="parameter" variability="fixed" initial="exact" description="segment 2: altitude target (absolute)">
    <Real unit="m" start="26000.0"/>
  </ScalarVariable>
  <ScalarVariable name="h_3" valueReference="132" causality="parameter" variability="fixed" initial="exact" description="segment 3: altitude target (absolute)">
    <Real unit="m" start="26000.0"/>
  </ScalarVariable>
  <ScalarVariable name="h_4" valueReference="133" causality="parameter" variability="fixed" initial="exact" description="segment 4: altitude target (absolute)">
    <Real unit="m" start="26000.0"/>
  </ScalarVariable>
  <ScalarVariable name="h_5" valueReference="134" causality="parameter" variability="fixed" initial="exact" description="segment 5: altitude target (absolute)">
    <Real unit="m" start="26000.0"/>
  </ScalarVariable>
  <ScalarVariable name="h_6" valueReference="135" causality="parameter" variability="fixed" initial="exact" description="segment 6: altitude target (absolute)">
    <Real unit="m" start="26000.0"/>
  </ScalarVariable>
  <ScalarVariable name="h_7" valueReference="136" causality="parameter" variability="fixed" initial="exact" description="segment 7: altitude target (absolute)">
    <Real unit="m" start="26000.0"/>
  </ScalarVariable>
  <ScalarVariable name="h_8" valueReference="137" causality="parameter" variability="fixed" initial="exact" description="segment 8: altitude target (absolute)">
    <Real unit="m" start="26000.0"/>
  </ScalarVariable>
  <ScalarVariable name="shaped_end" valueReference="140" causality="calculatedParameter" variability="fixed" initial="calculated" description="time at which the shaped references reach the final targets (sim::command shaped_end)">
    <Real unit="s"/>
  </ScalarVariable>
  <ScalarVariable name="segments" valueReference="1000" causality="parameter" variability="fixed" initial="exact" description="number of segments used, 0 .. 8 (0: hold v0, h0)">
    <Integer min="0" max="8" start="0"/>
  </ScalarVariable>
</ModelVariables>
<ModelStructure>
  <Outputs>
    <!-- v_ref and h_ref are r(t): they depend on time (issue 22 item 5). FMI 2.0.5 2.2.8: "The Knowns
         are 'inputs', 'continuous states' and 'independent variable' (usually time)"; "If present as
         empty list, the Unknown depends on none of the Knowns", and if dependencies is not present
         "it must be assumed that the Unknown depends on all Knowns". The Command has no inputs and no
         states, so "all Knowns" is exactly time: dependencies is left out. Time is not declared as a
         ScalarVariable (causality="independent"): FMI 2.0.5 2.2.7 makes it implicit when none is
         declared ("it is implicitly present with name = time"), an implicit variable has no index to
         list, and declaring one would add a variable to this FMU only (fmi2GetReal of it, a changed
         variable list for hosts such as fmpy and libcosim) for the same meaning. build_fmi3.rs renders
         the FMI 3.0 Outputs with dependencies="999" (time). -->
    <Unknown index="1"/>
    <Unknown index="2"/>
  </Outputs>
  <InitialUnknowns>
    <!-- Written by hand (tests/python/test_dependencies.py measures them): at the start v_ref = v0 and
         h_ref = h0; shaped_end (when the profile ends) is left without a list, so it reads every
         parameter. -->
    <Unknown index="1" dependencies="3"/>
    <Unknown index="2" dependencies="4"/>
    <Unknown index="31"/>
  </InitialUnknowns>
</ModelStructure>
</fmiModelDescription>
