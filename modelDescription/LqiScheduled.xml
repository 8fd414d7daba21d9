<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="LqiScheduled"
  guid="{3e8b1c47-9a2d-4f6e-b5c3-7d1a0e9f2b64}"
  description="Gain-scheduled LQI tracking controller (analysis::schedule, sim::tracking): u = u* + K [x - x_r; int_v; int_h], (K, x*, u*) interpolated at the reference (v_ref / a(h_ref), h_ref), conditional integration"
  author="waverider"
  version="0.1.0"
  copyright="waverider contributors"
  license="MIT OR Apache-2.0"
  generationTool="waverider (hand-reviewed modelDescription)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
<ModelExchange
  modelIdentifier="LqiScheduled"
  completedIntegratorStepNotNeeded="true"
  canNotUseMemoryManagementFunctions="true"
  canGetAndSetFMUstate="true"
  canSerializeFMUstate="true"
  providesDirectionalDerivative="false"/>
<CoSimulation
  modelIdentifier="LqiScheduled"
  canHandleVariableCommunicationStepSize="true"
  canNotUseMemoryManagementFunctions="true"
  canGetAndSetFMUstate="true"
  canSerializeFMUstate="true"
  providesDirectionalDerivative="false"/>
<UnitDefinitions>
  <Unit name="1/(m.s)2">
    <BaseUnit m="-2" s="-2"/>
  </Unit>
  <Unit name="1/m2">
    <BaseUnit m="-2"/>
  </Unit>
  <Unit name="1/s">
    <BaseUnit s="-1"/>
  </Unit>
  <Unit name="m">
    <BaseUnit m="1"/>
  </Unit>
  <Unit name="m.s">
    <BaseUnit m="1" s="1"/>
  </Unit>
  <Unit name="m/s">
    <BaseUnit m="1" s="-1"/>
  </Unit>
  <Unit name="rad">
    <BaseUnit rad="1"/>
    <DisplayUnit name="deg" factor="57.29577951308232"/>
  </Unit>
  <Unit name="rad/s">
    <BaseUnit rad="1" s="-1"/>
    <DisplayUnit name="deg/s" factor="57.29577951308232"/>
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
  <ScalarVariable name="v" valueReference="0" causality="input" variability="continuous" description="flight speed (plant output); start: the flexible design trim at Ma 8 / 26 km">
    <Real unit="m/s" start="2392.4506271395016"/>
  </ScalarVariable>
  <ScalarVariable name="alpha" valueReference="1" causality="input" variability="continuous" description="angle of attack (plant output); start: the flexible design trim at Ma 8 / 26 km">
    <Real unit="rad" displayUnit="deg" start="-0.003628744857857257"/>
  </ScalarVariable>
  <ScalarVariable name="q" valueReference="2" causality="input" variability="continuous" description="pitch rate (plant output); start: the flexible design trim at Ma 8 / 26 km">
    <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="h" valueReference="3" causality="input" variability="continuous" description="geometric altitude (plant output); start: the flexible design trim at Ma 8 / 26 km">
    <Real unit="m" start="26000.0"/>
  </ScalarVariable>
  <ScalarVariable name="theta" valueReference="4" causality="input" variability="continuous" description="pitch angle (plant output); start: the flexible design trim at Ma 8 / 26 km">
    <Real unit="rad" displayUnit="deg" start="-0.003628744857857257"/>
  </ScalarVariable>
  <ScalarVariable name="eta1" valueReference="5" causality="input" variability="continuous" description="1st bending mode generalized coordinate (mass-normalized) (plant output); start: the flexible design trim at Ma 8 / 26 km">
    <Real start="-11.063641517439228"/>
  </ScalarVariable>
  <ScalarVariable name="eta1_dot" valueReference="6" causality="input" variability="continuous" description="rate of eta1 (plant output); start: the flexible design trim at Ma 8 / 26 km">
    <Real unit="1/s" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="eta2" valueReference="7" causality="input" variability="continuous" description="2nd bending mode generalized coordinate (plant output); start: the flexible design trim at Ma 8 / 26 km">
    <Real start="-0.29104049172049473"/>
  </ScalarVariable>
  <ScalarVariable name="eta2_dot" valueReference="8" causality="input" variability="continuous" description="rate of eta2 (plant output); start: the flexible design trim at Ma 8 / 26 km">
    <Real unit="1/s" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="eta3" valueReference="9" causality="input" variability="continuous" description="3rd bending mode generalized coordinate (plant output); start: the flexible design trim at Ma 8 / 26 km">
    <Real start="0.749381005562957"/>
  </ScalarVariable>
  <ScalarVariable name="eta3_dot" valueReference="10" causality="input" variability="continuous" description="rate of eta3 (plant output); start: the flexible design trim at Ma 8 / 26 km">
    <Real unit="1/s" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="v_ref" valueReference="11" causality="input" variability="continuous" description="speed reference (Command output); start: the design trim's v, so left unconnected the controller holds the trim">
    <Real unit="m/s" start="2392.4506271395016"/>
  </ScalarVariable>
  <ScalarVariable name="h_ref" valueReference="12" causality="input" variability="continuous" description="altitude reference (Command output); start: the design trim's h">
    <Real unit="m" start="26000.0"/>
  </ScalarVariable>
  <ScalarVariable name="phi" valueReference="20" causality="output" variability="continuous" initial="calculated" description="commanded fuel equivalence ratio u* + K [x - x_r; int_v; int_h], limited">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="delta_e" valueReference="21" causality="output" variability="continuous" initial="calculated" description="commanded elevator deflection u* + K [x - x_r; int_v; int_h], limited">
    <Real unit="rad" displayUnit="deg"/>
  </ScalarVariable>
  <ScalarVariable name="int_v" valueReference="30" causality="local" variability="continuous" initial="exact" description="integrator state: integral of v - v_ref (Co-Simulation: forward Euler over each step; Model Exchange: continuous state)">
    <Real unit="m" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="int_h" valueReference="31" causality="local" variability="continuous" initial="exact" description="integrator state: integral of h - h_ref">
    <Real unit="m.s" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="der(int_v)" valueReference="32" causality="local" variability="continuous" initial="calculated" description="v - v_ref, or 0 while held by the conditional integration (anti-windup)">
    <Real unit="m/s" derivative="16"/>
  </ScalarVariable>
  <ScalarVariable name="der(int_h)" valueReference="33" causality="local" variability="continuous" initial="calculated" description="h - h_ref, or 0 while held by the conditional integration (anti-windup)">
    <Real unit="m" derivative="17"/>
  </ScalarVariable>
  <ScalarVariable name="mach_min" valueReference="150" causality="parameter" variability="fixed" initial="exact" description="design grid: first Mach number">
    <Real min="1.0" start="7.0"/>
  </ScalarVariable>
  <ScalarVariable name="mach_max" valueReference="151" causality="parameter" variability="fixed" initial="exact" description="design grid: last Mach number (included when (max - min)/step is an integer)">
    <Real min="1.0" start="9.0"/>
  </ScalarVariable>
  <ScalarVariable name="mach_step" valueReference="152" causality="parameter" variability="fixed" initial="exact" description="design grid: Mach step">
    <Real min="0.0" start="0.5"/>
  </ScalarVariable>
  <ScalarVariable name="altitude_min" valueReference="153" causality="parameter" variability="fixed" initial="exact" description="design grid: first altitude">
    <Real unit="m" start="24000.0" min="0.0" max="85999.0"/>
  </ScalarVariable>
  <ScalarVariable name="altitude_max" valueReference="154" causality="parameter" variability="fixed" initial="exact" description="design grid: last altitude">
    <Real unit="m" start="30000.0" min="0.0" max="85999.0"/>
  </ScalarVariable>
  <ScalarVariable name="altitude_step" valueReference="155" causality="parameter" variability="fixed" initial="exact" description="design grid: altitude step">
    <Real unit="m" min="0.0" start="1000.0"/>
  </ScalarVariable>
  <ScalarVariable name="q_v" valueReference="160" causality="parameter" variability="fixed" initial="exact" description="weight of v in Q (MODEL.md S-10.4)">
    <Real min="0.0" start="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="q_alpha" valueReference="161" causality="parameter" variability="fixed" initial="exact" description="weight of alpha in Q">
    <Real min="0.0" start="0.0001"/>
  </ScalarVariable>
  <ScalarVariable name="q_q" valueReference="162" causality="parameter" variability="fixed" initial="exact" description="weight of q in Q">
    <Real min="0.0" start="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="q_h" valueReference="163" causality="parameter" variability="fixed" initial="exact" description="weight of h in Q">
    <Real min="0.0" start="0.0001"/>
  </ScalarVariable>
  <ScalarVariable name="q_theta" valueReference="164" causality="parameter" variability="fixed" initial="exact" description="weight of theta in Q">
    <Real min="0.0" start="0.001"/>
  </ScalarVariable>
  <ScalarVariable name="q_eta" valueReference="165" causality="parameter" variability="fixed" initial="exact" description="weight of each eta_i and eta_i_dot in Q (flexible design model)">
    <Real min="0.0" start="0.0001"/>
  </ScalarVariable>
  <ScalarVariable name="r_phi" valueReference="166" causality="parameter" variability="fixed" initial="exact" description="weight of phi in R">
    <Real min="0.0" start="1000.0"/>
  </ScalarVariable>
  <ScalarVariable name="r_delta_e" valueReference="167" causality="parameter" variability="fixed" initial="exact" description="weight of delta_e in R">
    <Real min="0.0" start="1000.0"/>
  </ScalarVariable>
  <ScalarVariable name="q_int_v" valueReference="168" causality="parameter" variability="fixed" initial="exact" description="weight of int_v in Q (analysis::lqi IntegralWeights)">
    <Real unit="1/m2" min="0.0" start="0.0001"/>
  </ScalarVariable>
  <ScalarVariable name="q_int_h" valueReference="169" causality="parameter" variability="fixed" initial="exact" description="weight of int_h in Q">
    <Real unit="1/(m.s)2" min="0.0" start="1e-06"/>
  </ScalarVariable>
  <ScalarVariable name="phi_min" valueReference="170" causality="parameter" variability="fixed" initial="exact" description="output limit phi_min; a grid point whose trim input is outside the limits is not flyable">
    <Real start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="phi_max" valueReference="171" causality="parameter" variability="fixed" initial="exact" description="output limit phi_max; a grid point whose trim input is outside the limits is not flyable">
    <Real start="2.0"/>
  </ScalarVariable>
  <ScalarVariable name="delta_e_min" valueReference="172" causality="parameter" variability="fixed" initial="exact" description="output limit delta_e_min; a grid point whose trim input is outside the limits is not flyable">
    <Real unit="rad" displayUnit="deg" start="-0.5"/>
  </ScalarVariable>
  <ScalarVariable name="delta_e_max" valueReference="173" causality="parameter" variability="fixed" initial="exact" description="output limit delta_e_max; a grid point whose trim input is outside the limits is not flyable">
    <Real unit="rad" displayUnit="deg" start="1.2"/>
  </ScalarVariable>
  <ScalarVariable name="closed_loop_max_re" valueReference="431" causality="calculatedParameter" variability="fixed" initial="calculated" description="largest real part of the closed-loop eigenvalues (augmented design model) over the flyable grid points">
    <Real unit="1/s"/>
  </ScalarVariable>
  <ScalarVariable name="design_model" valueReference="1000" causality="parameter" variability="fixed" initial="exact" description="design model of the schedule: 1 rigid (5 states), 2 flexible (11 states, 3 modes)">
    <Integer min="1" max="2" start="2"/>
  </ScalarVariable>
  <ScalarVariable name="flyable_points" valueReference="1001" causality="calculatedParameter" variability="fixed" initial="calculated" description="number of flyable grid points (trimmed, trim input within the limits, CARE solved)">
    <Integer/>
  </ScalarVariable>
</ModelVariables>
<ModelStructure>
  <Outputs>
    <Unknown index="14" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 16 17"/>
    <Unknown index="15" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 16 17"/>
  </Outputs>
  <Derivatives>
    <Unknown index="18" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 16 17"/>
    <Unknown index="19" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 16 17"/>
  </Derivatives>
  <InitialUnknowns>
    <!-- Written by hand (tests/python/test_dependencies.py measures them): the outputs read the inputs
         and every parameter (the grid, the design model, the weights, the limits); der(int_v) = v -
         v_ref and der(int_h) = h - h_ref no parameter; flyable_points and closed_loop_max_re (over the
         flyable grid points, which the limits choose too) are left without a list: every parameter. -->
    <Unknown index="14" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 16 17 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 41"/>
    <Unknown index="15" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 16 17 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 41"/>
    <Unknown index="18" dependencies="1 12"/>
    <Unknown index="19" dependencies="4 13"/>
    <Unknown index="40"/>
    <Unknown index="42"/>
  </InitialUnknowns>
</ModelStructure>
</fmiModelDescription>
