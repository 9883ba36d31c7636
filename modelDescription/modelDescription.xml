<?xml version="1.0" encoding="UTF-8"?>
<!-- The one source of truth for the FMU's variables. build.rs reads this file and generates
     the Rust variable table and the Parameters structure from it; value references, once
     published, stay as they are. -->
<fmiModelDescription fmiVersion="2.0" modelName="Servovalve"
  guid="{7d3f6a2e-5b1c-4e8a-9f2d-d765a0b1c2e5}"
  description="Two-stage electro-hydraulic servovalve (torque motor, flapper/nozzle pilot, feedback spring, rounded-edge spool, integrated spool-position electronics): the bond-graph model of Xu, Bideaux, Sesmat, Sidhom and Brun (2010), D765-class default parameters (estimates)"
  author="servovalve-fmu developers" version="0.1.0" license="MIT OR Apache-2.0"
  generationTool="servovalve-fmu build.rs" variableNamingConvention="flat" numberOfEventIndicators="6">
  <ModelExchange modelIdentifier="servovalve" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="servovalve" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="A"><BaseUnit A="1"/><DisplayUnit name="mA" factor="1000"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/><DisplayUnit name="bar" factor="1e-5"/></Unit>
    <Unit name="m3/s"><BaseUnit m="3" s="-1"/><DisplayUnit name="l/min" factor="60000"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit>
    <Unit name="1"><BaseUnit /><DisplayUnit name="%" factor="100"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
    <Unit name="Pa.s"><BaseUnit kg="1" m="-1" s="-1"/></Unit>
    <Unit name="m3"><BaseUnit m="3"/><DisplayUnit name="cm3" factor="1e6"/><DisplayUnit name="l" factor="1e3"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N.m/A"><BaseUnit kg="1" m="2" s="-2" A="-1"/></Unit>
    <Unit name="A/m"><BaseUnit A="1" m="-1"/></Unit>
    <Unit name="A/(m.s)"><BaseUnit A="1" m="-1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="H"><BaseUnit kg="1" m="2" s="-2" A="-2"/></Unit>
    <Unit name="Ohm"><BaseUnit kg="1" m="2" s="-3" A="-2"/></Unit>
    <Unit name="V.s/rad"><BaseUnit kg="1" m="2" s="-2" A="-1" rad="-1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="Pa.s/m3"><BaseUnit kg="1" m="-4" s="-1"/><DisplayUnit name="bar/(l/min)" factor="1.6666666666666667e-10"/></Unit>
    <Unit name="K"><BaseUnit K="1"/><DisplayUnit name="degC" factor="1" offset="-273.15"/></Unit>
    <!-- Model Exchange: the states' and derivatives' units. -->
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m.s"><BaseUnit m="1" s="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/s"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="Pa/s"><BaseUnit kg="1" m="-1" s="-3"/></Unit>
    <Unit name="A/s"><BaseUnit A="1" s="-1"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Life-cycle events: instantiation, initialization, reset, termination, FMU states"/>
    <Category name="logSolver" description="Solver statistics of each communication step"/>
    <Category name="logFmiCalls" description="The name of every FMI function called"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard (a step the solver could not complete)"/>
    <Category name="logStatusError" description="Messages with status fmi2Error (always passed to the logger)"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal (always passed to the logger)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="0.02" stepSize="1e-4" tolerance="1e-3"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="u_cmd" valueReference="1" causality="input" variability="continuous" description="Spool position command, +-10 V = +-100 % of rated stroke (command drive)">
      <Real unit="V" min="-10.0" max="10.0" start="0.0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="i_in" valueReference="2" causality="input" variability="continuous" description="Torque-motor current, used in direct-current drive (drive_mode = 1)">
      <Real unit="A" displayUnit="mA" min="-1.0" max="1.0" start="0.0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="p_S" valueReference="3" causality="input" variability="continuous" description="Supply pressure, absolute">
      <Real unit="Pa" displayUnit="bar" min="0.0" max="1000000000.0" start="21100000.0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="p_T" valueReference="4" causality="input" variability="continuous" description="Tank pressure, absolute">
      <Real unit="Pa" displayUnit="bar" min="0.0" max="1000000000.0" start="100000.0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="p_A" valueReference="5" causality="input" variability="continuous" description="Pressure at load port A, absolute">
      <Real unit="Pa" displayUnit="bar" min="0.0" max="1000000000.0" start="10600000.0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="p_B" valueReference="6" causality="input" variability="continuous" description="Pressure at load port B, absolute">
      <Real unit="Pa" displayUnit="bar" min="0.0" max="1000000000.0" start="10600000.0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="q_A" valueReference="100" causality="output" variability="continuous" description="Flow out of port A into the load line">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="q_B" valueReference="101" causality="output" variability="continuous" description="Flow out of port B into the load line">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="q_S" valueReference="102" causality="output" variability="continuous" description="Flow drawn from supply (spool and pilot)">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="q_T" valueReference="103" causality="output" variability="continuous" description="Flow returned to tank (spool and pilot drain)">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="x_s" valueReference="104" causality="output" variability="continuous" description="Spool position, positive toward chamber R">
      <Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="x_s_rel" valueReference="105" causality="output" variability="continuous" description="Spool position as a fraction of the rated stroke x_s_max">
      <Real unit="1" displayUnit="%"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="theta_f" valueReference="106" causality="output" variability="continuous" description="Flapper/armature angle">
      <Real unit="rad" displayUnit="deg"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="x_f" valueReference="107" causality="output" variability="continuous" description="Flapper displacement at the nozzles, positive toward the right nozzle">
      <Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="p_L" valueReference="108" causality="output" variability="continuous" description="Left pilot chamber pressure, absolute">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="p_R" valueReference="109" causality="output" variability="continuous" description="Right pilot chamber pressure, absolute">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="p_E" valueReference="110" causality="output" variability="continuous" description="Pilot drain chamber pressure, absolute (algebraic)">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="i_tm" valueReference="111" causality="output" variability="continuous" description="Torque-motor current">
      <Real unit="A" displayUnit="mA"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="F_flow" valueReference="112" causality="output" variability="continuous" description="Steady flow force on the spool">
      <Real unit="N"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="cavitation" valueReference="120" causality="output" variability="discrete" description="True while a pilot chamber is at the vapour-pressure limit">
      <Boolean/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="flapper_contact" valueReference="121" causality="output" variability="discrete" description="True while the flapper touches a nozzle">
      <Boolean/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="spool_contact" valueReference="122" causality="output" variability="discrete" description="True while the spool touches an end cap">
      <Boolean/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="drive_mode" valueReference="2000" causality="parameter" variability="fixed" description="0: command u_cmd through the integrated spool-position controller; 1: direct current i_in into the torque motor">
      <Integer min="0" max="1" start="0"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="p_vap" valueReference="1000" causality="parameter" variability="tunable" description="Absolute vapour pressure of the oil (cavitation limit). Estimate.">
      <Real unit="Pa" displayUnit="bar" min="0.0" max="100000.0" start="3000.0"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="rho" valueReference="1001" causality="parameter" variability="fixed" description="Oil density, ISO VG 32 mineral oil at 40 C. Used when oil_grade = 0 (default); with oil_grade 32 or 46 the density follows T_oil instead.">
      <Real unit="kg/m3" min="500.0" max="1500.0" start="850.0"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="mu" valueReference="1002" causality="parameter" variability="fixed" description="Dynamic viscosity, 32 mm2/s x 850 kg/m3. Used when oil_grade = 0 (default); with oil_grade 32 or 46 the viscosity follows T_oil instead.">
      <Real unit="Pa.s" min="0.0001" max="1.0" start="0.0272"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="beta" valueReference="1003" causality="parameter" variability="fixed" description="Effective bulk modulus in the pilot chambers. Estimate (mineral oil with little air).">
      <Real unit="Pa" displayUnit="bar" min="10000000.0" max="10000000000.0" start="1500000000.0"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="d_n" valueReference="1004" causality="parameter" variability="fixed" description="Nozzle diameter. Estimate.">
      <Real unit="m" displayUnit="mm" min="1e-05" max="0.005" start="0.0005"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="x_f0" valueReference="1005" causality="parameter" variability="fixed" description="Null nozzle-flapper gap. Estimate, Merritt: x_f0 at most d_n/16.">
      <Real unit="m" displayUnit="mm" min="1e-06" max="0.001" start="3e-05"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="C_df" valueReference="1006" causality="parameter" variability="fixed" description="Discharge coefficient of the nozzle curtain. Estimate.">
      <Real unit="1" min="0.1" max="1.0" start="0.6"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="d_in" valueReference="1007" causality="parameter" variability="fixed" description="Fixed inlet orifice diameter (the paper's d_0). Estimate, from null matching C_d0 pi d_in^2/4 = C_df pi d_n x_f0, so that p_L = p_R = p_S/2 at null.">
      <Real unit="m" displayUnit="mm" min="1e-05" max="0.005" start="0.000212"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="C_d0" valueReference="1008" causality="parameter" variability="fixed" description="Discharge coefficient of the inlet orifices. Estimate.">
      <Real unit="1" min="0.1" max="1.0" start="0.8"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="d_d" valueReference="1009" causality="parameter" variability="fixed" description="Drain orifice diameter. Estimate: a few bar of back-pressure at the null pilot flow.">
      <Real unit="m" displayUnit="mm" min="1e-05" max="0.005" start="0.00078"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="C_dd" valueReference="1010" causality="parameter" variability="fixed" description="Discharge coefficient of the drain orifice. Estimate.">
      <Real unit="1" min="0.1" max="1.0" start="0.7"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="V_0" valueReference="1011" causality="parameter" variability="fixed" description="Volume of each pilot chamber at null. Estimate.">
      <Real unit="m3" displayUnit="cm3" min="1e-10" max="0.0001" start="1.5e-07"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="d_s" valueReference="1012" causality="parameter" variability="fixed" description="Spool diameter. Estimate.">
      <Real unit="m" displayUnit="mm" min="0.001" max="0.05" start="0.00635"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="w" valueReference="1013" causality="parameter" variability="fixed" description="Metering width of each spool orifice. Estimate, sized for 19 l/min at 70 bar at full stroke with C_d 0.61 (the paper takes the full circumference pi d_s).">
      <Real unit="m" displayUnit="mm" min="0.0001" max="0.2" start="0.0143"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="x_s_max" valueReference="1014" causality="parameter" variability="fixed" description="Rated stroke, reached at 10 V. Estimate.">
      <Real unit="m" displayUnit="mm" min="1e-05" max="0.01" start="0.0004"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="m_s" valueReference="1015" causality="parameter" variability="fixed" description="Spool plus sensor core mass. Estimate.">
      <Real unit="kg" min="0.0001" max="1.0" start="0.007"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="B_s" valueReference="1016" causality="parameter" variability="tunable" description="Spool viscous friction. Estimate: mu pi d_s (10 mm of lands) / e.">
      <Real unit="N.s/m" min="0.0" max="10000.0" start="3.6"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="e" valueReference="1017" causality="parameter" variability="fixed" description="Radial clearance of the spool. Estimate.">
      <Real unit="m" displayUnit="mm" min="1e-08" max="0.0001" start="1.5e-06"/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="d_r" valueReference="1018" causality="parameter" variability="fixed" description="Edge rounding diameter (edge radius d_r/2). Estimate.">
      <Real unit="m" displayUnit="mm" min="0.0" max="0.0001" start="4e-06"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="x_10" valueReference="1019" causality="parameter" variability="fixed" description="Underlap of orifice 1 (S->A) at null; negative: overlap. Estimate.">
      <Real unit="m" displayUnit="mm" min="-0.0001" max="0.0001" start="2e-06"/></ScalarVariable>
    <!-- 44 --><ScalarVariable name="x_20" valueReference="1020" causality="parameter" variability="fixed" description="Underlap of orifice 2 (A->T) at null; negative: overlap. Estimate.">
      <Real unit="m" displayUnit="mm" min="-0.0001" max="0.0001" start="2e-06"/></ScalarVariable>
    <!-- 45 --><ScalarVariable name="x_30" valueReference="1021" causality="parameter" variability="fixed" description="Underlap of orifice 3 (B->T) at null; negative: overlap. Estimate.">
      <Real unit="m" displayUnit="mm" min="-0.0001" max="0.0001" start="2e-06"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="x_40" valueReference="1022" causality="parameter" variability="fixed" description="Underlap of orifice 4 (S->B) at null; negative: overlap. Estimate.">
      <Real unit="m" displayUnit="mm" min="-0.0001" max="0.0001" start="2e-06"/></ScalarVariable>
    <!-- 47 --><ScalarVariable name="C_d_inf" valueReference="1023" causality="parameter" variability="fixed" description="Turbulent discharge coefficient of the metering orifices">
      <Real unit="1" min="0.1" max="1.0" start="0.61"/></ScalarVariable>
    <!-- 48 --><ScalarVariable name="delta" valueReference="1024" causality="parameter" variability="fixed" description="Laminar slope of the discharge coefficient, C_d = delta sqrt(Re). Estimate.">
      <Real unit="1" min="0.01" max="10.0" start="0.2"/></ScalarVariable>
    <!-- 49 --><ScalarVariable name="k_t" valueReference="1025" causality="parameter" variability="fixed" description="Transition length factor, L_t = k_t d_0. Estimate.">
      <Real unit="1" min="0.001" max="100.0" start="1.0"/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="J_f" valueReference="1026" causality="parameter" variability="fixed" description="Armature and flapper moment of inertia. Estimate.">
      <Real unit="kg.m2" min="1e-10" max="0.001" start="2.5e-07"/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="K_t" valueReference="1027" causality="parameter" variability="fixed" description="Flexure tube stiffness E_t I_t / l_t^3, net of the magnetic spring (K_t l_t^2 = 10 N m/rad). Estimate.">
      <Real unit="N/m" min="1.0" max="1000000000.0" start="156000.0"/></ScalarVariable>
    <!-- 52 --><ScalarVariable name="l_t" valueReference="1028" causality="parameter" variability="fixed" description="Flexure tube length. Estimate.">
      <Real unit="m" displayUnit="mm" min="0.0001" max="0.1" start="0.008"/></ScalarVariable>
    <!-- 53 --><ScalarVariable name="l_f" valueReference="1029" causality="parameter" variability="fixed" description="Armature to nozzle axis. Estimate.">
      <Real unit="m" displayUnit="mm" min="0.0001" max="0.1" start="0.009"/></ScalarVariable>
    <!-- 54 --><ScalarVariable name="l_r" valueReference="1030" causality="parameter" variability="fixed" description="Nozzle axis to feedback-spring tip. Estimate.">
      <Real unit="m" displayUnit="mm" min="0.0001" max="0.1" start="0.013"/></ScalarVariable>
    <!-- 55 --><ScalarVariable name="K_r" valueReference="1031" causality="parameter" variability="fixed" description="Feedback spring stiffness E_r I_r / l_r^3 (tip stiffness 3 K_r = 5e3 N/m: 40 mA holds full stroke); 0 for electric feedback only. Estimate.">
      <Real unit="N/m" min="0.0" max="100000000.0" start="1670.0"/></ScalarVariable>
    <!-- 56 --><ScalarVariable name="B_f" valueReference="1032" causality="parameter" variability="tunable" description="Armature rotational damping, 0.4 of critical. Estimate: with 0.1 of critical the loop spool integrator x armature mode is stable only below about 180 Hz crossover; 0.35 is the least that reaches 500 Hz.">
      <Real unit="N.m.s/rad" min="0.0" max="1.0" start="0.00126"/></ScalarVariable>
    <!-- 57 --><ScalarVariable name="K_m" valueReference="1033" causality="parameter" variability="tunable" description="Torque-motor gain, T_m = -K_m i. Estimate.">
      <Real unit="N.m/A" min="0.001" max="100.0" start="0.9"/></ScalarVariable>
    <!-- 58 --><ScalarVariable name="i_max" valueReference="1034" causality="parameter" variability="tunable" description="Current limit of the integrated driver. Estimate: 40 mA only just holds full stroke against the feedback spring; rated flow needs 45 mA and a 5 ms step 61 mA.">
      <Real unit="A" displayUnit="mA" min="0.0001" max="10.0" start="0.08"/></ScalarVariable>
    <!-- 59 --><ScalarVariable name="m_f" valueReference="1035" causality="parameter" variability="fixed" description="Flapper/armature translating mass of eq. (8); 0 gives the paper's reduced model (10)">
      <Real unit="kg" min="0.0" max="1.0" start="0.0"/></ScalarVariable>
    <!-- 60 --><ScalarVariable name="B_fG" valueReference="1036" causality="parameter" variability="tunable" description="Translational damping of the flexure-tube mode, used when m_f > 0. Estimate.">
      <Real unit="N.s/m" min="0.0" max="1000000.0" start="4.0"/></ScalarVariable>
    <!-- 61 --><ScalarVariable name="K_p" valueReference="1037" causality="parameter" variability="tunable" description="Proportional gain of the spool-position controller: the largest with 6 dB gain margin, 45 deg phase margin and at most 1 dB peak (parameters.md).">
      <Real unit="A/m" min="0.0" max="10000000.0" start="1150.0"/></ScalarVariable>
    <!-- 62 --><ScalarVariable name="K_I" valueReference="1038" causality="parameter" variability="tunable" description="Integral gain of the spool-position controller: puts the PI zero on the feedback-spring pole; needed because a P loop with the feedback spring keeps an 8 % static error.">
      <Real unit="A/(m.s)" min="0.0" max="10000000000.0" start="219000.0"/></ScalarVariable>
    <!-- 63 --><ScalarVariable name="x_s_stop" valueReference="1039" causality="parameter" variability="fixed" description="Spool travel to the end caps (hard stop)">
      <Real unit="m" displayUnit="mm" min="1e-05" max="0.01" start="0.0005"/></ScalarVariable>
    <!-- 64 --><ScalarVariable name="K_stop" valueReference="1040" causality="parameter" variability="fixed" description="Contact stiffness of the hard stops (spool end caps, flapper on nozzle)">
      <Real unit="N/m" min="1000.0" max="1000000000000.0" start="100000000.0"/></ScalarVariable>
    <!-- 65 --><ScalarVariable name="B_stop" valueReference="1041" causality="parameter" variability="fixed" description="Contact damping of the hard stops">
      <Real unit="N.s/m" min="0.0" max="100000000.0" start="1000.0"/></ScalarVariable>
    <!-- 66 --><ScalarVariable name="rtol" valueReference="1042" causality="parameter" variability="tunable" description="Relative tolerance of the stiff solver">
      <Real unit="1" min="1e-12" max="0.01" start="0.001"/></ScalarVariable>
    <!-- 67 --><ScalarVariable name="h_max" valueReference="1043" causality="parameter" variability="tunable" description="Largest internal solver step; 0 = none, the error estimate sets the step (the old solver method, kept for comparison, then takes a tenth of the fastest mechanical mode's period)">
      <Real unit="s" min="0.0" max="1.0" start="0.0"/></ScalarVariable>
    <!-- 68 --><ScalarVariable name="d_0" valueReference="1100" causality="calculatedParameter" variability="fixed" initial="calculated" description="Initial opening of a metering orifice at x_i = 0, eq. (13)">
      <Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 69 --><ScalarVariable name="x_0" valueReference="1101" causality="calculatedParameter" variability="fixed" initial="calculated" description="Equivalent length offset of the overlap law, eq. (17)">
      <Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 70 --><ScalarVariable name="k_I" valueReference="1102" causality="calculatedParameter" variability="fixed" initial="calculated" description="Transition coefficient of the overlap law, eq. (18)">
      <Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 71 --><ScalarVariable name="L_t" valueReference="1103" causality="calculatedParameter" variability="fixed" initial="calculated" description="Transition length L_t = k_t d_0">
      <Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 72 --><ScalarVariable name="A_s" valueReference="1104" causality="calculatedParameter" variability="fixed" initial="calculated" description="Spool end area pi d_s^2 / 4">
      <Real unit="m2"/></ScalarVariable>
    <!-- 73 --><ScalarVariable name="L_c" valueReference="1200" causality="parameter" variability="fixed" description="Torque-motor coil inductance, extension coil (effects.md): L_c di/dt = v - R_c i + K_b dtheta_f/dt. 0 (default): ideal current source, coil and driver off. Typical 0.05 H.">
      <Real unit="H" min="0.0" max="10.0" start="0.0"/></ScalarVariable>
    <!-- 74 --><ScalarVariable name="R_c" valueReference="1201" causality="parameter" variability="tunable" description="Coil resistance, used when L_c is above 0. Typical 80 Ohm.">
      <Real unit="Ohm" min="0.1" max="10000.0" start="80.0"/></ScalarVariable>
    <!-- 75 --><ScalarVariable name="K_b" valueReference="1202" causality="parameter" variability="tunable" description="Back-EMF constant of the torque motor, used when L_c is above 0; K_b = K_m conserves energy with T_m = -K_m i.">
      <Real unit="V.s/rad" min="0.0" max="100.0" start="0.9"/></ScalarVariable>
    <!-- 76 --><ScalarVariable name="K_drv" valueReference="1203" causality="parameter" variability="tunable" description="Current-driver gain, v = sat(K_drv (i_dem - i), +-V_max), used when L_c is above 0; (R_c + K_drv) / (2 pi L_c) = 2 kHz with L_c = 0.05 H.">
      <Real unit="Ohm" min="0.0" max="1000000.0" start="548.0"/></ScalarVariable>
    <!-- 77 --><ScalarVariable name="V_max" valueReference="1204" causality="parameter" variability="tunable" description="Voltage limit of the current driver, used when L_c is above 0.">
      <Real unit="V" min="0.1" max="1000.0" start="24.0"/></ScalarVariable>
    <!-- 78 --><ScalarVariable name="tau_m" valueReference="1205" causality="parameter" variability="fixed" description="Eddy-current lag of the torque, extension eddy: the torque follows -K_m i through a first-order lag. 0 (default): off. Typical 0.2 ms.">
      <Real unit="s" min="0.0" max="0.1" start="0.0"/></ScalarVariable>
    <!-- 79 --><ScalarVariable name="w_h" valueReference="1206" causality="parameter" variability="fixed" description="Magnetic hysteresis width, extension hysteresis: the torque follows the current through a play operator of this width. 0 (default): off. Typical 0.5 % of i_max.">
      <Real unit="A" displayUnit="mA" min="0.0" max="0.1" start="0.0"/></ScalarVariable>
    <!-- 80 --><ScalarVariable name="tau_d" valueReference="1207" causality="parameter" variability="fixed" description="Electronics delay of the current demand, extension delay (2nd-order Pade approximation, phase within 1 deg up to f tau_d = 0.2). 0 (default): off.">
      <Real unit="s" min="0.0" max="0.01" start="0.0"/></ScalarVariable>
    <!-- 81 --><ScalarVariable name="f_sensor" valueReference="1208" causality="parameter" variability="fixed" description="Bandwidth of the spool-position sensor (LVDT demodulator, 2nd-order low-pass), extension sensor: seen by the controller and the output x_s_meas. 0 (default): ideal sensor. Typical 1.5 kHz.">
      <Real unit="Hz" min="0.0" max="100000.0" start="0.0"/></ScalarVariable>
    <!-- 82 --><ScalarVariable name="zeta_sensor" valueReference="1209" causality="parameter" variability="tunable" description="Damping ratio of the spool-position sensor filter, used when f_sensor is above 0.">
      <Real unit="1" min="0.05" max="5.0" start="0.7"/></ScalarVariable>
    <!-- 83 --><ScalarVariable name="F_c" valueReference="1210" causality="parameter" variability="tunable" description="Coulomb friction on the spool, extension friction: F = -F_c tanh(v_s / v_c). 0 (default): off.">
      <Real unit="N" min="0.0" max="1000.0" start="0.0"/></ScalarVariable>
    <!-- 84 --><ScalarVariable name="v_c" valueReference="1211" causality="parameter" variability="tunable" description="Velocity scale of the smoothed Coulomb friction, used when F_c is above 0.">
      <Real unit="m/s" min="1e-06" max="1.0" start="0.001"/></ScalarVariable>
    <!-- 85 --><ScalarVariable name="air_fraction" valueReference="1212" causality="parameter" variability="tunable" description="Entrained air volume fraction in the pilot chambers at 1 bar, extension air: the effective bulk modulus falls at low pressure (isentropic air, kappa 1.4). 0 (default): off.">
      <Real unit="1" displayUnit="%" min="0.0" max="0.2" start="0.0"/></ScalarVariable>
    <!-- 86 --><ScalarVariable name="x_s_meas" valueReference="130" causality="output" variability="continuous" description="Spool position as the position sensor measures it (equal to x_s with the ideal sensor, f_sensor = 0)">
      <Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 87 --><ScalarVariable name="c_A" valueReference="7" causality="input" variability="continuous" description="TLM wave variable at port A (Hopsan convention: p_A_tlm = c_A + Zc_A q_A_tlm, q positive out of the valve), used when port_mode = 1">
      <Real unit="Pa" displayUnit="bar" min="-10000000000.0" max="10000000000.0" start="10600000.0"/></ScalarVariable>
    <!-- 88 --><ScalarVariable name="Zc_A" valueReference="8" causality="input" variability="continuous" description="TLM characteristic impedance at port A, used when port_mode = 1">
      <Real unit="Pa.s/m3" displayUnit="bar/(l/min)" min="1000.0" max="1e+16" start="10000000000.0"/></ScalarVariable>
    <!-- 89 --><ScalarVariable name="c_B" valueReference="9" causality="input" variability="continuous" description="TLM wave variable at port B (p_B_tlm = c_B + Zc_B q_B_tlm), used when port_mode = 1">
      <Real unit="Pa" displayUnit="bar" min="-10000000000.0" max="10000000000.0" start="10600000.0"/></ScalarVariable>
    <!-- 90 --><ScalarVariable name="Zc_B" valueReference="10" causality="input" variability="continuous" description="TLM characteristic impedance at port B, used when port_mode = 1">
      <Real unit="Pa.s/m3" displayUnit="bar/(l/min)" min="1000.0" max="1e+16" start="10000000000.0"/></ScalarVariable>
    <!-- 91 --><ScalarVariable name="port_mode" valueReference="2001" causality="parameter" variability="fixed" description="Hydraulic ports: 0 (default) pressures p_S, p_T, p_A, p_B in, flows out; 1 the load ports A and B as TLM ports (c, Zc in; p_X_tlm, q_X_tlm out, Hopsan convention), their pressures solved from p = c + Zc q inside the stiff solver (p_A, p_B then unused); 2 all four ports S, T, A, B as TLM ports (p_S, p_T, p_A, p_B then unused)">
      <Integer min="0" max="2" start="0"/></ScalarVariable>
    <!-- 92 --><ScalarVariable name="p_A_tlm" valueReference="131" causality="output" variability="continuous" description="Pressure at port A: the input p_A when port_mode = 0, solved from p_A_tlm = c_A + Zc_A q_A when port_mode = 1">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 93 --><ScalarVariable name="q_A_tlm" valueReference="132" causality="output" variability="continuous" description="TLM port A flow, positive out of the valve (Hopsan convention; equal to q_A)">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 94 --><ScalarVariable name="p_B_tlm" valueReference="133" causality="output" variability="continuous" description="Pressure at port B: the input p_B when port_mode = 0, solved from p_B_tlm = c_B + Zc_B q_B when port_mode = 1">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 95 --><ScalarVariable name="q_B_tlm" valueReference="134" causality="output" variability="continuous" description="TLM port B flow, positive out of the valve (Hopsan convention; equal to q_B)">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 96 --><ScalarVariable name="c_S" valueReference="11" causality="input" variability="continuous" description="TLM wave variable at the supply port S (p_S_tlm = c_S + Zc_S q_S_tlm, q positive out of the valve), used when port_mode = 2">
      <Real unit="Pa" displayUnit="bar" min="-10000000000.0" max="10000000000.0" start="21100000.0"/></ScalarVariable>
    <!-- 97 --><ScalarVariable name="Zc_S" valueReference="12" causality="input" variability="continuous" description="TLM characteristic impedance at the supply port S, used when port_mode = 2">
      <Real unit="Pa.s/m3" displayUnit="bar/(l/min)" min="1000.0" max="1e+16" start="10000000000.0"/></ScalarVariable>
    <!-- 98 --><ScalarVariable name="c_T" valueReference="13" causality="input" variability="continuous" description="TLM wave variable at the tank port T (p_T_tlm = c_T + Zc_T q_T_tlm), used when port_mode = 2">
      <Real unit="Pa" displayUnit="bar" min="-10000000000.0" max="10000000000.0" start="100000.0"/></ScalarVariable>
    <!-- 99 --><ScalarVariable name="Zc_T" valueReference="14" causality="input" variability="continuous" description="TLM characteristic impedance at the tank port T, used when port_mode = 2">
      <Real unit="Pa.s/m3" displayUnit="bar/(l/min)" min="1000.0" max="1e+16" start="10000000000.0"/></ScalarVariable>
    <!-- 100 --><ScalarVariable name="p_S_tlm" valueReference="135" causality="output" variability="continuous" description="Pressure at the supply port S: the input p_S when port_mode is 0 or 1, solved from p_S_tlm = c_S + Zc_S q_S_tlm when port_mode = 2">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 101 --><ScalarVariable name="q_S_tlm" valueReference="136" causality="output" variability="continuous" description="Supply port flow, positive out of the valve (Hopsan convention; equal to -q_S, so negative while the valve draws from supply)">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 102 --><ScalarVariable name="p_T_tlm" valueReference="137" causality="output" variability="continuous" description="Pressure at the tank port T: the input p_T when port_mode is 0 or 1, solved from p_T_tlm = c_T + Zc_T q_T_tlm when port_mode = 2">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 103 --><ScalarVariable name="q_T_tlm" valueReference="138" causality="output" variability="continuous" description="Tank port flow, positive out of the valve (Hopsan convention; equal to q_T)">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 104 --><ScalarVariable name="oil_grade" valueReference="2002" causality="parameter" variability="fixed" description="Oil: 0 (default) the parameters rho and mu as given; 32 or 46 an ISO VG 32 or 46 mineral hydraulic oil (HM/HLP, viscosity index about 100) at T_oil: viscosity by Walther's equation (ASTM D341) through 32 and 5.4 mm2/s (VG 32) or 46 and 6.8 mm2/s (VG 46) at 40 and 100 C, density rho_40 (1 - 6.5e-4/K (T_oil - 40 C)) with rho_40 850 or 860 kg/m3. Figures are typical data-sheet values (estimates). Only 0, 32 and 46 are accepted.">
      <Integer min="0" max="46" start="0"/></ScalarVariable>
    <!-- 105 --><ScalarVariable name="T_oil" valueReference="1213" causality="parameter" variability="fixed" description="Oil temperature, used when oil_grade is 32 or 46 (then the density and viscosity follow it, as the calculated parameters rho_oil and mu_oil give; GetReal of rho and mu still returns the parameters as given). The law's viscosity must stay within mu's range: T_oil at least 259.64 K (-13.5 C) for VG 32, 265.83 K (-7.3 C) for VG 46; colder is refused">
      <Real unit="K" displayUnit="degC" min="253.15" max="393.15" start="313.15"/></ScalarVariable>
    <!-- 106 --><ScalarVariable name="rho_oil" valueReference="1105" causality="calculatedParameter" variability="fixed" initial="calculated" description="Oil density in force: rho when oil_grade = 0, else the ISO VG grade's density at T_oil">
      <Real unit="kg/m3"/></ScalarVariable>
    <!-- 107 --><ScalarVariable name="mu_oil" valueReference="1106" causality="calculatedParameter" variability="fixed" initial="calculated" description="Dynamic viscosity of the oil in force: mu when oil_grade = 0, else the ISO VG grade's at T_oil (Walther's equation)">
      <Real unit="Pa.s"/></ScalarVariable>
    <!-- Model Exchange (value references 3000-3031): the continuous states in the order of
         fmi2GetContinuousStates, each followed by its derivative. The full set of the state
         layout (src/valve/layout.rs); a state of an effect switched off by its parameter is
         constant (derivative 0) and does not enter the equations. -->
    <!-- 108 --><ScalarVariable name="state.p_L" valueReference="3000" causality="local" variability="continuous" initial="calculated" description="Left pilot chamber pressure (continuous state 1)">
      <Real unit="Pa" displayUnit="bar" nominal="100000.0"/></ScalarVariable>
    <!-- 109 --><ScalarVariable name="der(state.p_L)" valueReference="3001" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.p_L">
      <Real unit="Pa/s" derivative="108"/></ScalarVariable>
    <!-- 110 --><ScalarVariable name="state.p_R" valueReference="3002" causality="local" variability="continuous" initial="calculated" description="Right pilot chamber pressure (continuous state 2)">
      <Real unit="Pa" displayUnit="bar" nominal="100000.0"/></ScalarVariable>
    <!-- 111 --><ScalarVariable name="der(state.p_R)" valueReference="3003" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.p_R">
      <Real unit="Pa/s" derivative="110"/></ScalarVariable>
    <!-- 112 --><ScalarVariable name="state.theta_f" valueReference="3004" causality="local" variability="continuous" initial="calculated" description="Flapper/armature angle (continuous state 3)">
      <Real unit="rad" nominal="0.001"/></ScalarVariable>
    <!-- 113 --><ScalarVariable name="der(state.theta_f)" valueReference="3005" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.theta_f">
      <Real unit="rad/s" derivative="112"/></ScalarVariable>
    <!-- 114 --><ScalarVariable name="state.omega_f" valueReference="3006" causality="local" variability="continuous" initial="calculated" description="Flapper/armature angular velocity (continuous state 4)">
      <Real unit="rad/s" nominal="1.0"/></ScalarVariable>
    <!-- 115 --><ScalarVariable name="der(state.omega_f)" valueReference="3007" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.omega_f">
      <Real unit="rad/s2" derivative="114"/></ScalarVariable>
    <!-- 116 --><ScalarVariable name="state.x_s" valueReference="3008" causality="local" variability="continuous" initial="calculated" description="Spool position (continuous state 5)">
      <Real unit="m" nominal="1e-05"/></ScalarVariable>
    <!-- 117 --><ScalarVariable name="der(state.x_s)" valueReference="3009" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.x_s">
      <Real unit="m/s" derivative="116"/></ScalarVariable>
    <!-- 118 --><ScalarVariable name="state.v_s" valueReference="3010" causality="local" variability="continuous" initial="calculated" description="Spool velocity (continuous state 6)">
      <Real unit="m/s" nominal="0.01"/></ScalarVariable>
    <!-- 119 --><ScalarVariable name="der(state.v_s)" valueReference="3011" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.v_s">
      <Real unit="m/s2" derivative="118"/></ScalarVariable>
    <!-- 120 --><ScalarVariable name="state.z_I" valueReference="3012" causality="local" variability="continuous" initial="calculated" description="Integral of the spool-position error (PI electronics) (continuous state 7)">
      <Real unit="m.s" nominal="1e-08"/></ScalarVariable>
    <!-- 121 --><ScalarVariable name="der(state.z_I)" valueReference="3013" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.z_I">
      <Real unit="m" derivative="120"/></ScalarVariable>
    <!-- 122 --><ScalarVariable name="state.x_fG" valueReference="3014" causality="local" variability="continuous" initial="calculated" description="Flexure-tube translation (full flapper model, m_f > 0; else constant) (continuous state 8)">
      <Real unit="m" nominal="1e-07"/></ScalarVariable>
    <!-- 123 --><ScalarVariable name="der(state.x_fG)" valueReference="3015" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.x_fG">
      <Real unit="m/s" derivative="122"/></ScalarVariable>
    <!-- 124 --><ScalarVariable name="state.v_fG" valueReference="3016" causality="local" variability="continuous" initial="calculated" description="Flexure-tube translation velocity (full flapper model, m_f > 0; else constant) (continuous state 9)">
      <Real unit="m/s" nominal="0.001"/></ScalarVariable>
    <!-- 125 --><ScalarVariable name="der(state.v_fG)" valueReference="3017" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.v_fG">
      <Real unit="m/s2" derivative="124"/></ScalarVariable>
    <!-- 126 --><ScalarVariable name="state.i_c" valueReference="3018" causality="local" variability="continuous" initial="calculated" description="Coil current (extension coil, L_c > 0; else constant) (continuous state 10)">
      <Real unit="A" displayUnit="mA" nominal="0.001"/></ScalarVariable>
    <!-- 127 --><ScalarVariable name="der(state.i_c)" valueReference="3019" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.i_c">
      <Real unit="A/s" derivative="126"/></ScalarVariable>
    <!-- 128 --><ScalarVariable name="state.T_m_lag" valueReference="3020" causality="local" variability="continuous" initial="calculated" description="Motor torque lagged by eddy currents (extension eddy, tau_m > 0; else constant) (continuous state 11)">
      <Real unit="N.m" nominal="0.001"/></ScalarVariable>
    <!-- 129 --><ScalarVariable name="der(state.T_m_lag)" valueReference="3021" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.T_m_lag">
      <Real unit="N.m/s" derivative="128"/></ScalarVariable>
    <!-- 130 --><ScalarVariable name="state.i_h" valueReference="3022" causality="local" variability="continuous" initial="calculated" description="Output of the hysteresis play operator (extension hysteresis, w_h > 0; else constant) (continuous state 12)">
      <Real unit="A" displayUnit="mA" nominal="0.001"/></ScalarVariable>
    <!-- 131 --><ScalarVariable name="der(state.i_h)" valueReference="3023" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.i_h">
      <Real unit="A/s" derivative="130"/></ScalarVariable>
    <!-- 132 --><ScalarVariable name="state.z_d1" valueReference="3024" causality="local" variability="continuous" initial="calculated" description="First state of the Pade delay (extension delay, tau_d > 0; else constant) (continuous state 13)">
      <Real unit="A" displayUnit="mA" nominal="0.001"/></ScalarVariable>
    <!-- 133 --><ScalarVariable name="der(state.z_d1)" valueReference="3025" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.z_d1">
      <Real unit="A/s" derivative="132"/></ScalarVariable>
    <!-- 134 --><ScalarVariable name="state.z_d2" valueReference="3026" causality="local" variability="continuous" initial="calculated" description="Second state of the Pade delay (extension delay, tau_d > 0; else constant) (continuous state 14)">
      <Real unit="A" displayUnit="mA" nominal="0.001"/></ScalarVariable>
    <!-- 135 --><ScalarVariable name="der(state.z_d2)" valueReference="3027" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.z_d2">
      <Real unit="A/s" derivative="134"/></ScalarVariable>
    <!-- 136 --><ScalarVariable name="state.x_m" valueReference="3028" causality="local" variability="continuous" initial="calculated" description="Measured spool position (extension sensor, f_sensor > 0; else constant) (continuous state 15)">
      <Real unit="m" nominal="1e-05"/></ScalarVariable>
    <!-- 137 --><ScalarVariable name="der(state.x_m)" valueReference="3029" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.x_m">
      <Real unit="m/s" derivative="136"/></ScalarVariable>
    <!-- 138 --><ScalarVariable name="state.v_m" valueReference="3030" causality="local" variability="continuous" initial="calculated" description="Rate of the measured spool position (extension sensor, f_sensor > 0; else constant) (continuous state 16)">
      <Real unit="m/s" nominal="0.01"/></ScalarVariable>
    <!-- 139 --><ScalarVariable name="der(state.v_m)" valueReference="3031" causality="local" variability="continuous" initial="calculated" description="Time derivative of state.v_m">
      <Real unit="m/s2" derivative="138"/></ScalarVariable>
    <!-- TLM wave outputs (issue 19 item 4): value references 1400-1499 -->
    <!-- 140 --><ScalarVariable name="w_A" valueReference="1400" causality="output" variability="continuous" description="TLM wave variable the valve sends into the line at port A, w_A = p_A_tlm + Zc_A q_A_tlm (q positive out of the valve), in every port mode: connect it to the c_A input of the line's other end (its c input), and that end's wave output to c_A here; the line delay is then the communication step">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 141 --><ScalarVariable name="w_B" valueReference="1401" causality="output" variability="continuous" description="TLM wave variable sent into the line at port B, w_B = p_B_tlm + Zc_B q_B_tlm, in every port mode (connect to the c input of the line's other end)">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 142 --><ScalarVariable name="w_S" valueReference="1402" causality="output" variability="continuous" description="TLM wave variable sent into the supply line at port S, w_S = p_S_tlm + Zc_S q_S_tlm, in every port mode (connect to the supply's c_S)">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 143 --><ScalarVariable name="w_T" valueReference="1403" causality="output" variability="continuous" description="TLM wave variable sent into the tank line at port T, w_T = p_T_tlm + Zc_T q_T_tlm, in every port mode">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <!-- Knowns: the inputs, then (Model Exchange) the continuous states (indices 108-138). -->
      <Unknown index="7" dependencies="3 4 5 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="8" dependencies="3 4 6 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="9" dependencies="3 4 5 6 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="10" dependencies="3 4 5 6 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="11" dependencies="116"/>
      <Unknown index="12" dependencies="116"/>
      <Unknown index="13" dependencies="112"/>
      <Unknown index="14" dependencies="112 122"/>
      <Unknown index="15" dependencies="108"/>
      <Unknown index="16" dependencies="110"/>
      <Unknown index="17" dependencies="4 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="18" dependencies="1 2 116 120 126 134 136"/>
      <Unknown index="19" dependencies="3 4 5 6 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="20" dependencies="108 110"/>
      <Unknown index="21" dependencies="112 114 122 124"/>
      <Unknown index="22" dependencies="116 118"/>
      <Unknown index="86" dependencies="116 136"/>
      <Unknown index="92" dependencies="3 4 5 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="93" dependencies="3 4 5 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="94" dependencies="3 4 6 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="95" dependencies="3 4 6 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="100" dependencies="3 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="101" dependencies="3 4 5 6 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="102" dependencies="4 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="103" dependencies="3 4 5 6 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="140" dependencies="3 4 5 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="141" dependencies="3 4 6 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="142" dependencies="3 4 5 6 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
      <Unknown index="143" dependencies="3 4 5 6 87 88 89 90 96 97 98 99 108 110 112 116 122"/>
    </Outputs>
    <Derivatives>
      <!-- No dependencies attribute: each derivative may depend on every state and input. -->
      <Unknown index="109"/>
      <Unknown index="111"/>
      <Unknown index="113"/>
      <Unknown index="115"/>
      <Unknown index="117"/>
      <Unknown index="119"/>
      <Unknown index="121"/>
      <Unknown index="123"/>
      <Unknown index="125"/>
      <Unknown index="127"/>
      <Unknown index="129"/>
      <Unknown index="131"/>
      <Unknown index="133"/>
      <Unknown index="135"/>
      <Unknown index="137"/>
      <Unknown index="139"/>
    </Derivatives>
    <InitialUnknowns>
      <!-- Knowns in Initialization Mode: the inputs and every parameter (initial = exact).
           tests/model_structure.rs checks each list numerically. -->
      <Unknown index="7" dependencies="3 4 5 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="8" dependencies="3 4 6 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="9" dependencies="3 4 5 6 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="10" dependencies="3 4 5 6 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies="3 4 25 28 29 30 31 32 33 34 96 98 104 105"/>
      <Unknown index="16" dependencies="3 4 25 28 29 30 31 32 33 34 96 98 104 105"/>
      <Unknown index="17" dependencies="3 4 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 96 97 98 99 104 105"/>
      <Unknown index="18" dependencies="1 2 23 38 58 61"/>
      <Unknown index="19" dependencies="3 4 5 6 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="20" dependencies="3 4 24 25 28 29 30 31 32 33 34 96 98 104 105"/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="68" dependencies="41 42"/>
      <Unknown index="69" dependencies="41 42 48"/>
      <Unknown index="70" dependencies="41 42 48 49"/>
      <Unknown index="71" dependencies="41 42 49"/>
      <Unknown index="72" dependencies="36"/>
      <Unknown index="86" dependencies=""/>
      <Unknown index="92" dependencies="3 4 5 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="93" dependencies="3 4 5 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="94" dependencies="3 4 6 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="95" dependencies="3 4 6 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="100" dependencies="3 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 96 97 98 99 104 105"/>
      <Unknown index="101" dependencies="3 4 5 6 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="102" dependencies="4 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 96 97 98 99 104 105"/>
      <Unknown index="103" dependencies="3 4 5 6 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="106" dependencies="25 104 105"/>
      <Unknown index="107" dependencies="26 104 105"/>
      <!-- Model Exchange: the states and their derivatives, on every known. -->
      <Unknown index="108"/>
      <Unknown index="109"/>
      <Unknown index="110"/>
      <Unknown index="111"/>
      <Unknown index="112"/>
      <Unknown index="113"/>
      <Unknown index="114"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="122"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="125"/>
      <Unknown index="126"/>
      <Unknown index="127"/>
      <Unknown index="128"/>
      <Unknown index="129"/>
      <Unknown index="130"/>
      <Unknown index="131"/>
      <Unknown index="132"/>
      <Unknown index="133"/>
      <Unknown index="134"/>
      <Unknown index="135"/>
      <Unknown index="136"/>
      <Unknown index="137"/>
      <Unknown index="138"/>
      <Unknown index="139"/>
      <Unknown index="140" dependencies="3 4 5 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="141" dependencies="3 4 6 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="142" dependencies="3 4 5 6 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
      <Unknown index="143" dependencies="3 4 5 6 25 26 28 29 30 31 32 33 34 37 41 42 43 44 45 46 47 48 49 87 88 89 90 91 96 97 98 99 104 105"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
