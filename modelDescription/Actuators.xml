<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Actuators"
  guid="{4b9e2d71-8c3a-4f05-b6d2-1e7a9c5f3d80}"
  description="Actuators between controller and plant (issue 26, model::actuators): elevator servo of second order with position and rate limits, fuel-valve lag, transport delay of both commands (Co-Simulation only)"
  author="waverider"
  version="0.1.0"
  copyright="waverider contributors"
  license="MIT OR Apache-2.0"
  generationTool="waverider (hand-reviewed modelDescription)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
<ModelExchange
  modelIdentifier="Actuators"
  completedIntegratorStepNotNeeded="true"
  canNotUseMemoryManagementFunctions="true"
  canGetAndSetFMUstate="true"
  canSerializeFMUstate="true"
  providesDirectionalDerivative="false"/>
<CoSimulation
  modelIdentifier="Actuators"
  canHandleVariableCommunicationStepSize="true"
  canNotUseMemoryManagementFunctions="true"
  canGetAndSetFMUstate="true"
  canSerializeFMUstate="true"
  providesDirectionalDerivative="false"/>
<UnitDefinitions>
  <Unit name="1/s">
    <BaseUnit s="-1"/>
  </Unit>
  <Unit name="rad">
    <BaseUnit rad="1"/>
    <DisplayUnit name="deg" factor="57.29577951308232"/>
  </Unit>
  <Unit name="rad/s">
    <BaseUnit rad="1" s="-1"/>
    <DisplayUnit name="deg/s" factor="57.29577951308232"/>
  </Unit>
  <Unit name="rad/s2">
    <BaseUnit rad="1" s="-2"/>
    <DisplayUnit name="deg/s2" factor="57.29577951308232"/>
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
<DefaultExperiment startTime="0.0" stopTime="30.0" stepSize="0.005"/>
<ModelVariables>
  <ScalarVariable name="phi_cmd" valueReference="0" causality="input" variability="continuous" description="commanded fuel equivalence ratio (the controller's phi); starts at the flexible design trim at Ma 8 / 26 km">
    <Real start="0.29133893595384003"/>
  </ScalarVariable>
  <ScalarVariable name="delta_e_cmd" valueReference="1" causality="input" variability="continuous" description="commanded elevator deflection (the controller's delta_e); starts at the flexible design trim">
    <Real unit="rad" displayUnit="deg" start="0.573798472756015"/>
  </ScalarVariable>
  <ScalarVariable name="phi" valueReference="20" causality="output" variability="continuous" initial="calculated" description="fuel equivalence ratio to the plant: phi_act">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="delta_e" valueReference="21" causality="output" variability="continuous" initial="calculated" description="elevator deflection to the plant: delta_e_act clipped to the position limits">
    <Real unit="rad" displayUnit="deg"/>
  </ScalarVariable>
  <ScalarVariable name="delta_e_act" valueReference="30" causality="local" variability="continuous" initial="calculated" description="servo position state (at rest at the inputs of the end of initialization)">
    <Real unit="rad" displayUnit="deg"/>
  </ScalarVariable>
  <ScalarVariable name="delta_e_act_dot" valueReference="31" causality="local" variability="continuous" initial="calculated" description="servo rate state">
    <Real unit="rad/s" displayUnit="deg/s"/>
  </ScalarVariable>
  <ScalarVariable name="phi_act" valueReference="32" causality="local" variability="continuous" initial="calculated" description="fuel-valve state">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="der(delta_e_act)" valueReference="33" causality="local" variability="continuous" initial="calculated" description="time derivative of delta_e_act">
    <Real unit="rad/s" displayUnit="deg/s" derivative="5"/>
  </ScalarVariable>
  <ScalarVariable name="der(delta_e_act_dot)" valueReference="34" causality="local" variability="continuous" initial="calculated" description="time derivative of delta_e_act_dot">
    <Real unit="rad/s2" displayUnit="deg/s2" derivative="6"/>
  </ScalarVariable>
  <ScalarVariable name="der(phi_act)" valueReference="35" causality="local" variability="continuous" initial="calculated" description="time derivative of phi_act">
    <Real unit="1/s" derivative="7"/>
  </ScalarVariable>
  <ScalarVariable name="servo_omega" valueReference="100" causality="parameter" variability="fixed" initial="exact" description="servo natural frequency (range (0, 1e4])">
    <Real unit="rad/s" min="0.0" max="10000.0" start="50.0"/>
  </ScalarVariable>
  <ScalarVariable name="servo_zeta" valueReference="101" causality="parameter" variability="fixed" initial="exact" description="servo damping ratio (range (0, 10])">
    <Real min="0.0" max="10.0" start="0.7"/>
  </ScalarVariable>
  <ScalarVariable name="servo_rate_limit" valueReference="102" causality="parameter" variability="fixed" initial="exact" description="servo rate limit (range (0, 1000])">
    <Real unit="rad/s" displayUnit="deg/s" min="0.0" max="1000.0" start="1.0"/>
  </ScalarVariable>
  <ScalarVariable name="servo_limit_min" valueReference="103" causality="parameter" variability="fixed" initial="exact" description="servo lower position limit (below servo_limit_max)">
    <Real unit="rad" displayUnit="deg" min="-1.5707963267948966" max="1.5707963267948966" start="-0.5"/>
  </ScalarVariable>
  <ScalarVariable name="servo_limit_max" valueReference="104" causality="parameter" variability="fixed" initial="exact" description="servo upper position limit">
    <Real unit="rad" displayUnit="deg" min="-1.5707963267948966" max="1.5707963267948966" start="1.2"/>
  </ScalarVariable>
  <ScalarVariable name="valve_tau" valueReference="105" causality="parameter" variability="fixed" initial="exact" description="fuel-valve time constant (range [1e-4, 100])">
    <Real unit="s" min="0.0001" max="100.0" start="0.05"/>
  </ScalarVariable>
  <ScalarVariable name="input_delay" valueReference="106" causality="parameter" variability="fixed" initial="exact" description="transport delay of both commands (0: none; Co-Simulation only, Model Exchange refuses a delay &gt; 0)">
    <Real unit="s" min="0.0" max="10.0" start="0.0"/>
  </ScalarVariable>
</ModelVariables>
<ModelStructure>
  <Outputs>
    <Unknown index="3" dependencies="7"/>
    <Unknown index="4" dependencies="5"/>
  </Outputs>
  <Derivatives>
    <Unknown index="8" dependencies="6"/>
    <Unknown index="9" dependencies="2 5 6"/>
    <Unknown index="10" dependencies="1 7"/>
  </Derivatives>
  <InitialUnknowns>
    <!-- The states start at rest at the commands (Actuators::rest): delta_e_act at delta_e_cmd
         within the servo's limits, delta_e_act_dot at 0, phi_act at phi_cmd; so phi starts at
         phi_cmd, delta_e at delta_e_cmd within the limits, and the derivatives at 0. Written by
         hand (tests/python/test_dependencies.py measures them). -->
    <Unknown index="3" dependencies="1"/>
    <Unknown index="4" dependencies="2 14 15"/>
    <Unknown index="5" dependencies="2 14 15"/>
    <Unknown index="6" dependencies=""/>
    <Unknown index="7" dependencies="1"/>
    <Unknown index="8" dependencies=""/>
    <Unknown index="9" dependencies=""/>
    <Unknown index="10" dependencies=""/>
  </InitialUnknowns>
</ModelStructure>
</fmiModelDescription>
