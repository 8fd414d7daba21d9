<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="LqrFlexible"
  guid="{4f65a0f3-1080-4022-a003-7263b0196201}"
  description="LQR controller designed on the flexible (11-state) model at (mach0, h0): u = u* + K (x - x*), MODEL.md S-10.4"
  author="waverider"
  version="0.1.0"
  copyright="waverider contributors"
  license="MIT OR Apache-2.0"
  generationTool="waverider (hand-reviewed modelDescription)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
<ModelExchange
  modelIdentifier="LqrFlexible"
  completedIntegratorStepNotNeeded="true"
  canNotUseMemoryManagementFunctions="true"
  canGetAndSetFMUstate="true"
  canSerializeFMUstate="true"
  providesDirectionalDerivative="false"/>
<CoSimulation
  modelIdentifier="LqrFlexible"
  canHandleVariableCommunicationStepSize="true"
  canNotUseMemoryManagementFunctions="true"
  canGetAndSetFMUstate="true"
  canSerializeFMUstate="true"
  providesDirectionalDerivative="false"/>
<UnitDefinitions>
  <Unit name="1/s">
    <BaseUnit s="-1"/>
  </Unit>
  <Unit name="J/(kg.K)">
    <BaseUnit m="2" s="-2" K="-1"/>
  </Unit>
  <Unit name="J/kg">
    <BaseUnit m="2" s="-2"/>
  </Unit>
  <Unit name="kg.m2/m">
    <BaseUnit kg="1" m="1"/>
  </Unit>
  <Unit name="kg/m">
    <BaseUnit kg="1" m="-1"/>
  </Unit>
  <Unit name="m">
    <BaseUnit m="1"/>
  </Unit>
  <Unit name="m/s">
    <BaseUnit m="1" s="-1"/>
  </Unit>
  <Unit name="m/s2">
    <BaseUnit m="1" s="-2"/>
  </Unit>
  <Unit name="m2/m">
    <BaseUnit m="1"/>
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
<DefaultExperiment startTime="0.0" stopTime="30.0" stepSize="0.005"/>
<ModelVariables>
  <ScalarVariable name="v" valueReference="0" causality="input" variability="continuous" description="flight speed (plant output)">
    <Real unit="m/s" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="alpha" valueReference="1" causality="input" variability="continuous" description="angle of attack (plant output)">
    <Real unit="rad" displayUnit="deg" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="q" valueReference="2" causality="input" variability="continuous" description="pitch rate (plant output)">
    <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="h" valueReference="3" causality="input" variability="continuous" description="geometric altitude (plant output)">
    <Real unit="m" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="theta" valueReference="4" causality="input" variability="continuous" description="pitch angle (plant output)">
    <Real unit="rad" displayUnit="deg" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="eta1" valueReference="5" causality="input" variability="continuous" description="1st bending mode generalized coordinate (mass-normalized) (plant output)">
    <Real start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="eta1_dot" valueReference="6" causality="input" variability="continuous" description="rate of eta1 (plant output)">
    <Real unit="1/s" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="eta2" valueReference="7" causality="input" variability="continuous" description="2nd bending mode generalized coordinate (plant output)">
    <Real start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="eta2_dot" valueReference="8" causality="input" variability="continuous" description="rate of eta2 (plant output)">
    <Real unit="1/s" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="eta3" valueReference="9" causality="input" variability="continuous" description="3rd bending mode generalized coordinate (plant output)">
    <Real start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="eta3_dot" valueReference="10" causality="input" variability="continuous" description="rate of eta3 (plant output)">
    <Real unit="1/s" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="phi" valueReference="20" causality="output" variability="continuous" initial="calculated" description="commanded fuel equivalence ratio u* + K (x - x*), limited">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="delta_e" valueReference="21" causality="output" variability="continuous" initial="calculated" description="commanded elevator deflection u* + K (x - x*), limited">
    <Real unit="rad" displayUnit="deg"/>
  </ScalarVariable>
  <ScalarVariable name="L_v" valueReference="100" causality="parameter" variability="fixed" initial="exact" description="total vehicle length [S]">
    <Real unit="m" start="30.48"/>
  </ScalarVariable>
  <ScalarVariable name="L_f" valueReference="101" causality="parameter" variability="fixed" initial="exact" description="forebody length [S]">
    <Real unit="m" start="14.33"/>
  </ScalarVariable>
  <ScalarVariable name="L_a" valueReference="102" causality="parameter" variability="fixed" initial="exact" description="aftbody length [S]">
    <Real unit="m" start="10.06"/>
  </ScalarVariable>
  <ScalarVariable name="tau1l" valueReference="103" causality="parameter" variability="fixed" initial="exact" description="lower forebody turn angle [S]">
    <Real unit="rad" displayUnit="deg" start="0.10821041362364843"/>
  </ScalarVariable>
  <ScalarVariable name="tau1u" valueReference="104" causality="parameter" variability="fixed" initial="exact" description="upper forebody turn angle [S]">
    <Real unit="rad" displayUnit="deg" start="0.05235987755982989"/>
  </ScalarVariable>
  <ScalarVariable name="tau2" valueReference="105" causality="parameter" variability="fixed" initial="exact" description="aftbody vertex angle [S]">
    <Real unit="rad" displayUnit="deg" start="0.25028021473598683"/>
  </ScalarVariable>
  <ScalarVariable name="h_i" valueReference="106" causality="parameter" variability="fixed" initial="exact" description="engine inlet height per metre of span [S]">
    <Real unit="m" start="1.0"/>
  </ScalarVariable>
  <ScalarVariable name="A_d" valueReference="107" causality="parameter" variability="fixed" initial="exact" description="diffuser area ratio A2/A1 [S]">
    <Real start="1.0"/>
  </ScalarVariable>
  <ScalarVariable name="A_n" valueReference="108" causality="parameter" variability="fixed" initial="exact" description="inner nozzle area ratio A_exit/A3 [S]">
    <Real start="6.25"/>
  </ScalarVariable>
  <ScalarVariable name="S_e" valueReference="109" causality="parameter" variability="fixed" initial="exact" description="elevator area per metre of span [S]">
    <Real unit="m2/m" start="1.58"/>
  </ScalarVariable>
  <ScalarVariable name="x_e" valueReference="110" causality="parameter" variability="fixed" initial="exact" description="elevator aerodynamic centre x (nose origin, forward) [S]">
    <Real unit="m" start="-25.9"/>
  </ScalarVariable>
  <ScalarVariable name="z_e" valueReference="111" causality="parameter" variability="fixed" initial="exact" description="elevator aerodynamic centre z (down) [S]">
    <Real unit="m" start="1.1"/>
  </ScalarVariable>
  <ScalarVariable name="x_cg" valueReference="112" causality="parameter" variability="fixed" initial="exact" description="centre of gravity x (nose origin, forward) [S]">
    <Real unit="m" start="-16.8"/>
  </ScalarVariable>
  <ScalarVariable name="z_cg" valueReference="113" causality="parameter" variability="fixed" initial="exact" description="centre of gravity z (down) [S]">
    <Real unit="m" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="z_T" valueReference="114" causality="parameter" variability="fixed" initial="exact" description="thrust moment arm below the CG [BD]">
    <Real unit="m" start="2.548"/>
  </ScalarVariable>
  <ScalarVariable name="m" valueReference="115" causality="parameter" variability="fixed" initial="exact" description="mass per metre of span [S]">
    <Real unit="kg/m" start="2000.0"/>
  </ScalarVariable>
  <ScalarVariable name="I_yy" valueReference="116" causality="parameter" variability="fixed" initial="exact" description="pitch inertia per metre of span [S]">
    <Real unit="kg.m2/m" start="500000.0"/>
  </ScalarVariable>
  <ScalarVariable name="H_f" valueReference="117" causality="parameter" variability="fixed" initial="exact" description="fuel heat of reaction [S]">
    <Real unit="J/kg" start="119789000.0"/>
  </ScalarVariable>
  <ScalarVariable name="eta_c" valueReference="118" causality="parameter" variability="fixed" initial="exact" description="combustion efficiency [S]">
    <Real start="0.9"/>
  </ScalarVariable>
  <ScalarVariable name="c_p" valueReference="119" causality="parameter" variability="fixed" initial="exact" description="specific heat at constant pressure [S]">
    <Real unit="J/(kg.K)" start="1004.832"/>
  </ScalarVariable>
  <ScalarVariable name="f_st" valueReference="120" causality="parameter" variability="fixed" initial="exact" description="stoichiometric fuel/air ratio [S]">
    <Real start="0.0291"/>
  </ScalarVariable>
  <ScalarVariable name="zeta" valueReference="121" causality="parameter" variability="fixed" initial="exact" description="modal damping ratio [S]">
    <Real start="0.02"/>
  </ScalarVariable>
  <ScalarVariable name="omega1" valueReference="122" causality="parameter" variability="fixed" initial="exact" description="1st bending mode frequency [S]">
    <Real unit="rad/s" displayUnit="deg/s" start="22.2"/>
  </ScalarVariable>
  <ScalarVariable name="omega2" valueReference="123" causality="parameter" variability="fixed" initial="exact" description="2nd bending mode frequency [S]">
    <Real unit="rad/s" displayUnit="deg/s" start="48.1"/>
  </ScalarVariable>
  <ScalarVariable name="omega3" valueReference="124" causality="parameter" variability="fixed" initial="exact" description="3rd bending mode frequency [S]">
    <Real unit="rad/s" displayUnit="deg/s" start="94.8"/>
  </ScalarVariable>
  <ScalarVariable name="R_E" valueReference="125" causality="parameter" variability="fixed" initial="exact" description="Earth radius for gravity [A]">
    <Real unit="m" start="6371000.0"/>
  </ScalarVariable>
  <ScalarVariable name="g0" valueReference="126" causality="parameter" variability="fixed" initial="exact" description="sea-level gravity [A]">
    <Real unit="m/s2" start="9.80665"/>
  </ScalarVariable>
  <ScalarVariable name="m_modal" valueReference="127" causality="parameter" variability="fixed" initial="exact" description="modal normalisation mass, 0 = equal to m [A]">
    <Real unit="kg/m" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="modes" valueReference="1000" causality="parameter" variability="fixed" initial="exact" description="bending modes of the design model, 1 .. 3">
    <Integer start="3" min="1" max="3"/>
  </ScalarVariable>
  <ScalarVariable name="elastic_coupling" valueReference="1001" causality="parameter" variability="fixed" initial="exact" description="elastic coupling of the design model: 1 = kinematic, 2 = seed_literal">
    <Integer start="1" min="1" max="2"/>
  </ScalarVariable>
  <ScalarVariable name="mach0" valueReference="150" causality="parameter" variability="fixed" initial="exact" description="design flight Mach number">
    <Real start="8.0"/>
  </ScalarVariable>
  <ScalarVariable name="h0" valueReference="151" causality="parameter" variability="fixed" initial="exact" description="design altitude">
    <Real unit="m" start="26000.0" min="0.0" max="85999.0"/>
  </ScalarVariable>
  <ScalarVariable name="q_v" valueReference="160" causality="parameter" variability="fixed" initial="exact" description="LQR state weight on v (MODEL.md S-10.4)">
    <Real start="0.01" min="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="q_alpha" valueReference="161" causality="parameter" variability="fixed" initial="exact" description="LQR state weight on alpha (MODEL.md S-10.4)">
    <Real start="0.0001" min="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="q_q" valueReference="162" causality="parameter" variability="fixed" initial="exact" description="LQR state weight on q (MODEL.md S-10.4)">
    <Real start="0.01" min="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="q_h" valueReference="163" causality="parameter" variability="fixed" initial="exact" description="LQR state weight on h (MODEL.md S-10.4)">
    <Real start="0.0001" min="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="q_theta" valueReference="164" causality="parameter" variability="fixed" initial="exact" description="LQR state weight on theta (MODEL.md S-10.4)">
    <Real start="0.001" min="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="q_eta" valueReference="165" causality="parameter" variability="fixed" initial="exact" description="LQR state weight on each eta_i and eta_i_dot (flexible design) (MODEL.md S-10.4)">
    <Real start="0.0001" min="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="r_phi" valueReference="166" causality="parameter" variability="fixed" initial="exact" description="LQR input weight on phi (MODEL.md S-10.4)">
    <Real start="1000.0" min="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="r_delta_e" valueReference="167" causality="parameter" variability="fixed" initial="exact" description="LQR input weight on delta_e (MODEL.md S-10.4)">
    <Real start="1000.0" min="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="phi_min" valueReference="170" causality="parameter" variability="fixed" initial="exact" description="lower limit of the phi command">
    <Real start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="phi_max" valueReference="171" causality="parameter" variability="fixed" initial="exact" description="upper limit of the phi command">
    <Real start="2.0"/>
  </ScalarVariable>
  <ScalarVariable name="delta_e_min" valueReference="172" causality="parameter" variability="fixed" initial="exact" description="lower limit of the delta_e command">
    <Real unit="rad" displayUnit="deg" start="-0.5"/>
  </ScalarVariable>
  <ScalarVariable name="delta_e_max" valueReference="173" causality="parameter" variability="fixed" initial="exact" description="upper limit of the delta_e command">
    <Real unit="rad" displayUnit="deg" start="1.2"/>
  </ScalarVariable>
  <ScalarVariable name="K[1,1]" valueReference="300" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of phi on v">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[1,2]" valueReference="301" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of phi on alpha">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[1,3]" valueReference="302" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of phi on q">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[1,4]" valueReference="303" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of phi on h">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[1,5]" valueReference="304" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of phi on theta">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[1,6]" valueReference="305" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of phi on eta1">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[1,7]" valueReference="306" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of phi on eta1_dot">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[1,8]" valueReference="307" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of phi on eta2">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[1,9]" valueReference="308" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of phi on eta2_dot">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[1,10]" valueReference="309" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of phi on eta3">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[1,11]" valueReference="310" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of phi on eta3_dot">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[2,1]" valueReference="311" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of delta_e on v">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[2,2]" valueReference="312" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of delta_e on alpha">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[2,3]" valueReference="313" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of delta_e on q">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[2,4]" valueReference="314" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of delta_e on h">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[2,5]" valueReference="315" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of delta_e on theta">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[2,6]" valueReference="316" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of delta_e on eta1">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[2,7]" valueReference="317" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of delta_e on eta1_dot">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[2,8]" valueReference="318" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of delta_e on eta2">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[2,9]" valueReference="319" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of delta_e on eta2_dot">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[2,10]" valueReference="320" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of delta_e on eta3">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="K[2,11]" valueReference="321" causality="calculatedParameter" variability="fixed" initial="calculated" description="gain of delta_e on eta3_dot">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="x_trim[1]" valueReference="400" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim v">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="x_trim[2]" valueReference="401" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim alpha">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="x_trim[3]" valueReference="402" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim q">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="x_trim[4]" valueReference="403" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim h">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="x_trim[5]" valueReference="404" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim theta">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="x_trim[6]" valueReference="405" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim eta1">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="x_trim[7]" valueReference="406" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim eta1_dot">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="x_trim[8]" valueReference="407" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim eta2">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="x_trim[9]" valueReference="408" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim eta2_dot">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="x_trim[10]" valueReference="409" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim eta3">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="x_trim[11]" valueReference="410" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim eta3_dot">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="u_trim[1]" valueReference="420" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim phi">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="u_trim[2]" valueReference="421" causality="calculatedParameter" variability="fixed" initial="calculated" description="design trim delta_e">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="riccati_residual" valueReference="430" causality="calculatedParameter" variability="fixed" initial="calculated" description="relative residual of the CARE solution">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="closed_loop_max_re" valueReference="431" causality="calculatedParameter" variability="fixed" initial="calculated" description="largest real part of the design closed-loop eigenvalues">
    <Real/>
  </ScalarVariable>
</ModelVariables>
<ModelStructure>
  <Outputs>
    <Unknown index="12" dependencies="1 2 3 4 5 6 7 8 9 10 11"/>
    <Unknown index="13" dependencies="1 2 3 4 5 6 7 8 9 10 11"/>
  </Outputs>
  <InitialUnknowns>
    <!-- Written by hand (tests/python/test_dependencies.py measures them): the outputs u = sat(u* + K (x
         - x*)) read the inputs, the design's parameters and their own output limits; K and the design's
         figures the design's parameters (every parameter but the limits); x_trim and u_trim the trim's
         (the design's but the weights q_*, r_* and the damping zeta). -->
    <Unknown index="12" dependencies="1 2 3 4 5 6 7 8 9 10 11 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55"/>
    <Unknown index="13" dependencies="1 2 3 4 5 6 7 8 9 10 11 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 56 57"/>
    <Unknown index="58" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="59" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="60" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="61" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="62" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="63" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="64" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="65" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="66" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="67" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="68" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="69" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="70" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="71" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="72" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="73" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="74" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="75" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="76" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="77" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="78" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="79" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="80" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="81" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="82" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="83" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="84" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="85" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="86" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="87" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="88" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="89" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="90" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="91" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="92" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 36 37 38 39 40 41 42 43 44 45"/>
    <Unknown index="93" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
    <Unknown index="94" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53"/>
  </InitialUnknowns>
</ModelStructure>
</fmiModelDescription>
