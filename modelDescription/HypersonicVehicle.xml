<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="HypersonicVehicle"
  guid="{09a886ee-520f-4a44-b3e6-cd98af2bd7cf}"
  description="Flexible air-breathing hypersonic vehicle (Xiao, Zhang and Lu 2015 / Bolender-Doman), MODEL.md"
  author="waverider"
  version="0.1.0"
  copyright="waverider contributors"
  license="MIT OR Apache-2.0"
  generationTool="waverider (hand-reviewed modelDescription)"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">
<ModelExchange
  modelIdentifier="HypersonicVehicle"
  completedIntegratorStepNotNeeded="true"
  canNotUseMemoryManagementFunctions="true"
  canGetAndSetFMUstate="true"
  canSerializeFMUstate="true"
  providesDirectionalDerivative="true"/>
<CoSimulation
  modelIdentifier="HypersonicVehicle"
  canHandleVariableCommunicationStepSize="true"
  canNotUseMemoryManagementFunctions="true"
  canGetAndSetFMUstate="true"
  canSerializeFMUstate="true"
  providesDirectionalDerivative="true"/>
<UnitDefinitions>
  <Unit name="1/s">
    <BaseUnit s="-1"/>
  </Unit>
  <Unit name="1/s2">
    <BaseUnit s="-2"/>
  </Unit>
  <Unit name="J/(kg.K)">
    <BaseUnit m="2" s="-2" K="-1"/>
  </Unit>
  <Unit name="J/kg">
    <BaseUnit m="2" s="-2"/>
  </Unit>
  <Unit name="N.m/m">
    <BaseUnit kg="1" m="1" s="-2"/>
  </Unit>
  <Unit name="N/m">
    <BaseUnit kg="1" s="-2"/>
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
  <Unit name="rad/s2">
    <BaseUnit rad="1" s="-2"/>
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
<DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.005"/>
<ModelVariables>
  <ScalarVariable name="v" valueReference="0" causality="output" variability="continuous" initial="calculated" description="flight speed (state)">
    <Real unit="m/s" nominal="10.0"/>
  </ScalarVariable>
  <ScalarVariable name="alpha" valueReference="1" causality="output" variability="continuous" initial="calculated" description="angle of attack (state)">
    <Real unit="rad" displayUnit="deg" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="q" valueReference="2" causality="output" variability="continuous" initial="calculated" description="pitch rate (state)">
    <Real unit="rad/s" displayUnit="deg/s" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="h" valueReference="3" causality="output" variability="continuous" initial="calculated" description="geometric altitude (state)">
    <Real unit="m" nominal="10.0"/>
  </ScalarVariable>
  <ScalarVariable name="theta" valueReference="4" causality="output" variability="continuous" initial="calculated" description="pitch angle (state)">
    <Real unit="rad" displayUnit="deg" nominal="0.01"/>
  </ScalarVariable>
  <ScalarVariable name="eta1" valueReference="5" causality="output" variability="continuous" initial="calculated" description="1st bending mode generalized coordinate (mass-normalized) (state)">
    <Real nominal="0.1"/>
  </ScalarVariable>
  <ScalarVariable name="eta1_dot" valueReference="6" causality="output" variability="continuous" initial="calculated" description="rate of eta1 (state)">
    <Real unit="1/s" nominal="1.0"/>
  </ScalarVariable>
  <ScalarVariable name="eta2" valueReference="7" causality="output" variability="continuous" initial="calculated" description="2nd bending mode generalized coordinate (state)">
    <Real nominal="0.1"/>
  </ScalarVariable>
  <ScalarVariable name="eta2_dot" valueReference="8" causality="output" variability="continuous" initial="calculated" description="rate of eta2 (state)">
    <Real unit="1/s" nominal="1.0"/>
  </ScalarVariable>
  <ScalarVariable name="eta3" valueReference="9" causality="output" variability="continuous" initial="calculated" description="3rd bending mode generalized coordinate (state)">
    <Real nominal="0.1"/>
  </ScalarVariable>
  <ScalarVariable name="eta3_dot" valueReference="10" causality="output" variability="continuous" initial="calculated" description="rate of eta3 (state)">
    <Real unit="1/s" nominal="1.0"/>
  </ScalarVariable>
  <ScalarVariable name="mach" valueReference="11" causality="output" variability="continuous" initial="calculated" description="freestream Mach number (at the state and input of the last step)">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="gamma" valueReference="12" causality="output" variability="continuous" initial="calculated" description="flight-path angle theta - alpha (at the state and input of the last step)">
    <Real unit="rad" displayUnit="deg"/>
  </ScalarVariable>
  <ScalarVariable name="thrust" valueReference="13" causality="output" variability="continuous" initial="calculated" description="scramjet thrust along x_B (at the state and input of the last step)">
    <Real unit="N/m"/>
  </ScalarVariable>
  <ScalarVariable name="lift" valueReference="14" causality="output" variability="continuous" initial="calculated" description="aerodynamic lift (at the state and input of the last step)">
    <Real unit="N/m"/>
  </ScalarVariable>
  <ScalarVariable name="drag" valueReference="15" causality="output" variability="continuous" initial="calculated" description="aerodynamic drag (at the state and input of the last step)">
    <Real unit="N/m"/>
  </ScalarVariable>
  <ScalarVariable name="pitching_moment" valueReference="16" causality="output" variability="continuous" initial="calculated" description="aerodynamic pitching moment about the CG (at the state and input of the last step)">
    <Real unit="N.m/m"/>
  </ScalarVariable>
  <ScalarVariable name="der(v)" valueReference="30" causality="local" variability="continuous" initial="calculated" description="time derivative of v">
    <Real unit="m/s2" derivative="1"/>
  </ScalarVariable>
  <ScalarVariable name="der(alpha)" valueReference="31" causality="local" variability="continuous" initial="calculated" description="time derivative of alpha">
    <Real unit="rad/s" displayUnit="deg/s" derivative="2"/>
  </ScalarVariable>
  <ScalarVariable name="der(q)" valueReference="32" causality="local" variability="continuous" initial="calculated" description="time derivative of q">
    <Real unit="rad/s2" derivative="3"/>
  </ScalarVariable>
  <ScalarVariable name="der(h)" valueReference="33" causality="local" variability="continuous" initial="calculated" description="time derivative of h">
    <Real unit="m/s" derivative="4"/>
  </ScalarVariable>
  <ScalarVariable name="der(theta)" valueReference="34" causality="local" variability="continuous" initial="calculated" description="time derivative of theta">
    <Real unit="rad/s" displayUnit="deg/s" derivative="5"/>
  </ScalarVariable>
  <ScalarVariable name="der(eta1)" valueReference="35" causality="local" variability="continuous" initial="calculated" description="time derivative of eta1">
    <Real unit="1/s" derivative="6"/>
  </ScalarVariable>
  <ScalarVariable name="der(eta1_dot)" valueReference="36" causality="local" variability="continuous" initial="calculated" description="time derivative of eta1_dot">
    <Real unit="1/s2" derivative="7"/>
  </ScalarVariable>
  <ScalarVariable name="der(eta2)" valueReference="37" causality="local" variability="continuous" initial="calculated" description="time derivative of eta2">
    <Real unit="1/s" derivative="8"/>
  </ScalarVariable>
  <ScalarVariable name="der(eta2_dot)" valueReference="38" causality="local" variability="continuous" initial="calculated" description="time derivative of eta2_dot">
    <Real unit="1/s2" derivative="9"/>
  </ScalarVariable>
  <ScalarVariable name="der(eta3)" valueReference="39" causality="local" variability="continuous" initial="calculated" description="time derivative of eta3">
    <Real unit="1/s" derivative="10"/>
  </ScalarVariable>
  <ScalarVariable name="der(eta3_dot)" valueReference="40" causality="local" variability="continuous" initial="calculated" description="time derivative of eta3_dot">
    <Real unit="1/s2" derivative="11"/>
  </ScalarVariable>
  <ScalarVariable name="choked" valueReference="2000" causality="output" variability="discrete" initial="calculated" description="thermal choking flag of the combustor (MODEL.md S-7.5)">
    <Boolean/>
  </ScalarVariable>
  <ScalarVariable name="phi" valueReference="20" causality="input" variability="continuous" description="fuel equivalence ratio (>= 0)">
    <Real start="0.29133893595384974" min="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="delta_e" valueReference="21" causality="input" variability="continuous" description="elevator deflection, trailing edge down positive">
    <Real unit="rad" displayUnit="deg" start="0.57379847275604"/>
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
  <ScalarVariable name="modes" valueReference="1000" causality="parameter" variability="fixed" initial="exact" description="number of bending modes kept, 0 (rigid model) .. 3">
    <Integer start="3" min="0" max="3"/>
  </ScalarVariable>
  <ScalarVariable name="elastic_coupling" valueReference="1001" causality="parameter" variability="fixed" initial="exact" description="elastic coupling: 1 = kinematic (MODEL.md S-8.5), 2 = seed_literal (S-8.5a)">
    <Integer start="1" min="1" max="2"/>
  </ScalarVariable>
  <ScalarVariable name="mach0" valueReference="150" causality="parameter" variability="fixed" initial="exact" description="flight Mach number of the initial trim">
    <Real start="8.0"/>
  </ScalarVariable>
  <ScalarVariable name="h0" valueReference="151" causality="parameter" variability="fixed" initial="exact" description="altitude of the initial trim">
    <Real unit="m" start="26000.0" min="0.0" max="85999.0"/>
  </ScalarVariable>
  <ScalarVariable name="trim_start" valueReference="2001" causality="parameter" variability="fixed" initial="exact" description="start at the trim of (mach0, h0); false: untrimmed level flight v = mach0 a(h0), alpha = theta = 0, eta = 0">
    <Boolean start="true"/>
  </ScalarVariable>
  <ScalarVariable name="dv0" valueReference="152" causality="parameter" variability="fixed" initial="exact" description="initial speed perturbation">
    <Real unit="m/s" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="dalpha0" valueReference="153" causality="parameter" variability="fixed" initial="exact" description="initial angle-of-attack perturbation">
    <Real unit="rad" displayUnit="deg" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="dq0" valueReference="154" causality="parameter" variability="fixed" initial="exact" description="initial pitch-rate perturbation">
    <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="dh0" valueReference="155" causality="parameter" variability="fixed" initial="exact" description="initial altitude perturbation">
    <Real unit="m" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="dtheta0" valueReference="156" causality="parameter" variability="fixed" initial="exact" description="initial pitch-angle perturbation">
    <Real unit="rad" displayUnit="deg" start="0.0"/>
  </ScalarVariable>
  <ScalarVariable name="tolerance" valueReference="157" causality="parameter" variability="fixed" initial="exact" description="integrator error tolerance relative to the per-state scale of MODEL.md (S-10.5)">
    <Real start="1e-08" min="1e-14" max="1e-3"/>
  </ScalarVariable>
  <ScalarVariable name="max_steps" valueReference="1002" causality="parameter" variability="fixed" initial="exact" description="maximum integrator steps per communication step">
    <Integer start="100000" min="1"/>
  </ScalarVariable>
  <ScalarVariable name="v_trim" valueReference="200" causality="calculatedParameter" variability="fixed" initial="calculated" description="trim speed">
    <Real unit="m/s"/>
  </ScalarVariable>
  <ScalarVariable name="alpha_trim" valueReference="201" causality="calculatedParameter" variability="fixed" initial="calculated" description="trim angle of attack (= theta)">
    <Real unit="rad" displayUnit="deg"/>
  </ScalarVariable>
  <ScalarVariable name="phi_trim" valueReference="202" causality="calculatedParameter" variability="fixed" initial="calculated" description="trim fuel equivalence ratio">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="delta_e_trim" valueReference="203" causality="calculatedParameter" variability="fixed" initial="calculated" description="trim elevator deflection">
    <Real unit="rad" displayUnit="deg"/>
  </ScalarVariable>
  <ScalarVariable name="eta1_trim" valueReference="204" causality="calculatedParameter" variability="fixed" initial="calculated" description="trim eta1">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="eta2_trim" valueReference="205" causality="calculatedParameter" variability="fixed" initial="calculated" description="trim eta2">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="eta3_trim" valueReference="206" causality="calculatedParameter" variability="fixed" initial="calculated" description="trim eta3">
    <Real/>
  </ScalarVariable>
  <ScalarVariable name="trim_residual" valueReference="207" causality="calculatedParameter" variability="fixed" initial="calculated" description="max scaled trim residual (MODEL.md S-10.1)">
    <Real/>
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
    <Unknown index="12" dependencies="1 4"/>
    <Unknown index="13" dependencies="2 5"/>
    <Unknown index="14" dependencies="1 2 4 6 8 10 30"/>
    <Unknown index="15" dependencies="1 2 4 6 8 10 30 31"/>
    <Unknown index="16" dependencies="1 2 4 6 8 10 30 31"/>
    <Unknown index="17" dependencies="1 2 4 6 8 10 30 31"/>
    <Unknown index="29" dependencies="1 2 4 6 8 10 30"/>
  </Outputs>
  <Derivatives>
    <Unknown index="18" dependencies="1 2 4 5 6 8 10 30 31"/>
    <Unknown index="19" dependencies="1 2 3 4 5 6 8 10 30 31"/>
    <Unknown index="20" dependencies="1 2 4 6 8 10 30 31"/>
    <Unknown index="21" dependencies="1 2 5"/>
    <Unknown index="22" dependencies="3"/>
    <Unknown index="23" dependencies="7"/>
    <Unknown index="24" dependencies="1 2 4 6 7 8 10 30 31"/>
    <Unknown index="25" dependencies="9"/>
    <Unknown index="26" dependencies="1 2 4 6 8 9 10 30 31"/>
    <Unknown index="27" dependencies="11"/>
    <Unknown index="28" dependencies="1 2 4 6 8 10 11 30 31"/>
  </Derivatives>
  <InitialUnknowns>
    <!-- The states' and calculated parameters' dependencies are written by hand from the start
         equations: v = mach0 a(h0) + dv0, h = h0 + dh0, q = dq0, every eta_dot 0; alpha (+ dalpha0),
         theta (+ dtheta0), the eta and the trim values from the trim of (mach0, h0), which reads every
         vehicle parameter but the damping zeta (and trim_start chooses it). They equal the
         finite-difference sparsity of tests/python/test_dependencies.py. build.rs (build_deps.rs)
         fills in the outputs' and derivatives' from them, as this line allows:
         build_deps: the outputs read the parameters through the states -->
    <Unknown index="1" dependencies="62 63 65"/>
    <Unknown index="2" dependencies="32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 54 55 56 57 58 59 60 61 62 63 64 66"/>
    <Unknown index="3" dependencies="67"/>
    <Unknown index="4" dependencies="63 68"/>
    <Unknown index="5" dependencies="32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 54 55 56 57 58 59 60 61 62 63 64 69"/>
    <Unknown index="6" dependencies="32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 54 55 56 57 58 59 60 61 62 63 64"/>
    <Unknown index="7" dependencies=""/>
    <Unknown index="8" dependencies="32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 54 55 56 57 58 59 60 61 62 63 64"/>
    <Unknown index="9" dependencies=""/>
    <Unknown index="10" dependencies="32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 54 55 56 57 58 59 60 61 62 63 64"/>
    <Unknown index="11" dependencies=""/>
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
    <Unknown index="72" dependencies="62 63"/>
    <Unknown index="73" dependencies="32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 54 55 56 57 58 59 60 61 62 63"/>
    <Unknown index="74" dependencies="32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 54 55 56 57 58 59 60 61 62 63"/>
    <Unknown index="75" dependencies="32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 54 55 56 57 58 59 60 61 62 63"/>
    <Unknown index="76" dependencies="32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 54 55 56 57 58 59 60 61 62 63"/>
    <Unknown index="77" dependencies="32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 54 55 56 57 58 59 60 61 62 63"/>
    <Unknown index="78" dependencies="32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 54 55 56 57 58 59 60 61 62 63"/>
    <Unknown index="79" dependencies="32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 54 55 56 57 58 59 60 61 62 63"/>
  </InitialUnknowns>
</ModelStructure>
</fmiModelDescription>
