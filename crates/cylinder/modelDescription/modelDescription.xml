<?xml version="1.0" encoding="UTF-8"?>
<!-- The one source of truth for the cylinder FMU's variables. build.rs (through the shared
     generator crates/md-codegen) reads this file and generates the Rust variable table,
     Parameters, Inputs and Outputs from it; value references, once published, stay. -->
<fmiModelDescription fmiVersion="2.0" modelName="Cylinder"
  guid="{3c9e1f52-8a47-4d06-b2e5-c7110d4a9f60}"
  description="Double-acting differential hydraulic cylinder with moving mass, viscous and Coulomb friction, end stops, chamber compressibility with a vapour-pressure floor, internal and external leakage; ports as flows in / pressures out or as TLM ports (Hopsan convention)"
  author="servovalve-fmu developers" version="0.1.0" license="MIT OR Apache-2.0"
  generationTool="servovalve-fmu md-codegen" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="cylinder" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/><DisplayUnit name="bar" factor="1e-5"/></Unit>
    <Unit name="m3/s"><BaseUnit m="3" s="-1"/><DisplayUnit name="l/min" factor="60000"/></Unit>
    <Unit name="Pa.s/m3"><BaseUnit kg="1" m="-4" s="-1"/><DisplayUnit name="bar/(l/min)" factor="1.6666666666666667e-10"/></Unit>
    <Unit name="m3/(s.Pa)"><BaseUnit kg="-1" m="4" s="1"/><DisplayUnit name="(l/min)/bar" factor="6e9"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="m3"><BaseUnit m="3"/><DisplayUnit name="cm3" factor="1e6"/><DisplayUnit name="l" factor="1e3"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="1"><BaseUnit /></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Life-cycle events: instantiation, initialization, reset, termination, FMU states"/>
    <Category name="logSolver" description="Solver statistics of each communication step"/>
    <Category name="logFmiCalls" description="The name of every FMI function called"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages with status fmi2Discard (a step the solver could not complete, or a non-physical state)"/>
    <Category name="logStatusError" description="Messages with status fmi2Error (always passed to the logger)"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal (always passed to the logger)"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="0.1" stepSize="1e-4" tolerance="1e-3"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="q_A" valueReference="1" causality="input" variability="continuous" description="Flow into chamber A through port A, used when port_mode = 0 (connect the valve output q_A here)">
      <Real unit="m3/s" displayUnit="l/min" min="-1.0" max="1.0" start="0.0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="q_B" valueReference="2" causality="input" variability="continuous" description="Flow into chamber B through port B, used when port_mode = 0 (connect the valve output q_B here)">
      <Real unit="m3/s" displayUnit="l/min" min="-1.0" max="1.0" start="0.0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="c_A" valueReference="3" causality="input" variability="continuous" description="TLM wave variable at port A (Hopsan convention: p_A_tlm = c_A + Zc_A q_A_tlm), used when port_mode = 1">
      <Real unit="Pa" displayUnit="bar" min="-10000000000.0" max="10000000000.0" start="5000000.0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="Zc_A" valueReference="4" causality="input" variability="continuous" description="TLM characteristic impedance at port A, used when port_mode = 1">
      <Real unit="Pa.s/m3" displayUnit="bar/(l/min)" min="1000.0" max="1e+16" start="10000000000.0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="c_B" valueReference="5" causality="input" variability="continuous" description="TLM wave variable at port B (p_B_tlm = c_B + Zc_B q_B_tlm), used when port_mode = 1">
      <Real unit="Pa" displayUnit="bar" min="-10000000000.0" max="10000000000.0" start="6666666.666666667"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="Zc_B" valueReference="6" causality="input" variability="continuous" description="TLM characteristic impedance at port B, used when port_mode = 1">
      <Real unit="Pa.s/m3" displayUnit="bar/(l/min)" min="1000.0" max="1e+16" start="10000000000.0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="F_L" valueReference="7" causality="input" variability="continuous" description="External load force on the rod, positive against extension (static equilibrium: p_A A_A - p_B A_B = F_L)">
      <Real unit="N" min="-100000000.0" max="100000000.0" start="0.0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="x_p" valueReference="100" causality="output" variability="continuous" description="Piston position, 0 at the A-side end of the stroke (chamber A at its dead volume), L_s at the B side">
      <Real unit="m" displayUnit="mm"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="v_p" valueReference="101" causality="output" variability="continuous" description="Piston velocity, positive extending">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="p_A" valueReference="102" causality="output" variability="continuous" description="Pressure in chamber A (piston side), absolute">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="p_B" valueReference="103" causality="output" variability="continuous" description="Pressure in chamber B (rod side), absolute">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="p_A_tlm" valueReference="104" causality="output" variability="continuous" description="TLM port A pressure (the chamber pressure p_A), in both port modes">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="q_A_tlm" valueReference="105" causality="output" variability="continuous" description="TLM port A flow, positive OUT of the cylinder (Hopsan convention): (p_A - c_A)/Zc_A when port_mode = 1, -q_A when port_mode = 0">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="p_B_tlm" valueReference="106" causality="output" variability="continuous" description="TLM port B pressure (the chamber pressure p_B), in both port modes">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="q_B_tlm" valueReference="107" causality="output" variability="continuous" description="TLM port B flow, positive OUT of the cylinder: (p_B - c_B)/Zc_B when port_mode = 1, -q_B when port_mode = 0">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="F_p" valueReference="108" causality="output" variability="continuous" description="Hydraulic force on the piston, p_A A_A - p_B A_B, positive extending">
      <Real unit="N"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="V_A" valueReference="109" causality="output" variability="continuous" description="Volume of chamber A, V_A0 + A_A x_p">
      <Real unit="m3" displayUnit="cm3"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="V_B" valueReference="110" causality="output" variability="continuous" description="Volume of chamber B, V_B0 + A_B (L_s - x_p)">
      <Real unit="m3" displayUnit="cm3"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="q_int" valueReference="111" causality="output" variability="continuous" description="Internal leakage across the piston seal, from A to B">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="q_ext" valueReference="112" causality="output" variability="continuous" description="External leakage from both chambers to p_amb">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="end_stop" valueReference="120" causality="output" variability="discrete" description="True while the piston presses into an end stop">
      <Boolean/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="cavitation" valueReference="121" causality="output" variability="discrete" description="True while a chamber is at the vapour-pressure limit">
      <Boolean/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="port_mode" valueReference="2000" causality="parameter" variability="fixed" description="0: flows q_A, q_B in, pressures out (the valve&#x27;s complementary causality); 1: TLM ports (c, Zc in; p, q out), Hopsan convention">
      <Integer min="0" max="1" start="0"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="init_mode" valueReference="2001" causality="parameter" variability="fixed" description="0: chambers start at p_A0 and p_B0; 1: chamber B starts at the pressure that balances p_A0 and the load F_L at the start (p_B0 unused)">
      <Integer min="0" max="1" start="1"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="d_p" valueReference="1000" causality="parameter" variability="fixed" description="Piston (bore) diameter">
      <Real unit="m" displayUnit="mm" min="0.001" max="1.0" start="0.04"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="d_r" valueReference="1001" causality="parameter" variability="fixed" description="Rod diameter (0: no rod, equal areas)">
      <Real unit="m" displayUnit="mm" min="0.0" max="1.0" start="0.02"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="L_s" valueReference="1002" causality="parameter" variability="fixed" description="Stroke">
      <Real unit="m" displayUnit="mm" min="0.001" max="10.0" start="0.2"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="V_A0" valueReference="1003" causality="parameter" variability="fixed" description="Dead volume of chamber A (ports, lines inside the cylinder) at x_p = 0. Estimate.">
      <Real unit="m3" displayUnit="cm3" min="1e-09" max="1.0" start="2e-05"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="V_B0" valueReference="1004" causality="parameter" variability="fixed" description="Dead volume of chamber B at x_p = L_s. Estimate.">
      <Real unit="m3" displayUnit="cm3" min="1e-09" max="1.0" start="2e-05"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="beta" valueReference="1005" causality="parameter" variability="fixed" description="Effective bulk modulus of the oil in the chambers. Estimate (mineral oil, some air, steel tube).">
      <Real unit="Pa" displayUnit="bar" min="10000000.0" max="10000000000.0" start="1200000000.0"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="p_vap" valueReference="1006" causality="parameter" variability="tunable" description="Absolute vapour pressure of the oil: a draining chamber stops there (cavitation). Estimate.">
      <Real unit="Pa" displayUnit="bar" min="0.0" max="100000.0" start="3000.0"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="m" valueReference="1007" causality="parameter" variability="fixed" description="Moving mass: piston, rod and load">
      <Real unit="kg" min="0.001" max="1000000000.0" start="20.0"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="B_v" valueReference="1008" causality="parameter" variability="tunable" description="Viscous friction coefficient. Estimate.">
      <Real unit="N.s/m" min="0.0" max="100000000.0" start="2000.0"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="F_c" valueReference="1009" causality="parameter" variability="tunable" description="Coulomb friction force, regularised as F_c tanh(v_p / v_c). Estimate.">
      <Real unit="N" min="0.0" max="1000000.0" start="100.0"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="v_c" valueReference="1010" causality="parameter" variability="tunable" description="Velocity scale of the regularised Coulomb friction">
      <Real unit="m/s" min="1e-06" max="1.0" start="0.001"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="K_stop" valueReference="1011" causality="parameter" variability="fixed" description="Contact stiffness of the end stops">
      <Real unit="N/m" min="1000.0" max="10000000000000.0" start="1000000000.0"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="B_stop" valueReference="1012" causality="parameter" variability="fixed" description="Contact damping of the end stops">
      <Real unit="N.s/m" min="0.0" max="1000000000.0" start="100000.0"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="C_int" valueReference="1013" causality="parameter" variability="tunable" description="Internal (piston-seal) leakage conductance, q_int = C_int (p_A - p_B). 0: tight seal. Typical 1e-13.">
      <Real unit="m3/(s.Pa)" displayUnit="(l/min)/bar" min="0.0" max="1e-08" start="0.0"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="C_ext" valueReference="1014" causality="parameter" variability="tunable" description="External (rod-seal) leakage conductance of chamber B, C_ext (p_B - p_amb). 0: tight seal. Typical 1e-14.">
      <Real unit="m3/(s.Pa)" displayUnit="(l/min)/bar" min="0.0" max="1e-08" start="0.0"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="p_amb" valueReference="1015" causality="parameter" variability="tunable" description="Ambient (drain) pressure of the external leakage, absolute">
      <Real unit="Pa" displayUnit="bar" min="0.0" max="10000000.0" start="100000.0"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="x_0" valueReference="1016" causality="parameter" variability="fixed" description="Initial piston position (at rest)">
      <Real unit="m" displayUnit="mm" min="0.0" max="10.0" start="0.1"/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="p_A0" valueReference="1017" causality="parameter" variability="fixed" description="Initial pressure of chamber A, absolute">
      <Real unit="Pa" displayUnit="bar" min="0.0" max="1000000000.0" start="5000000.0"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="p_B0" valueReference="1018" causality="parameter" variability="fixed" description="Initial pressure of chamber B, absolute, used when init_mode = 0">
      <Real unit="Pa" displayUnit="bar" min="0.0" max="1000000000.0" start="5000000.0"/></ScalarVariable>
    <!-- 44 --><ScalarVariable name="p_max" valueReference="1019" causality="parameter" variability="tunable" description="Largest credible chamber pressure (proof pressure): a step ending above it is discarded as non-physical. Estimate.">
      <Real unit="Pa" displayUnit="bar" min="1000000.0" max="10000000000.0" start="100000000.0"/></ScalarVariable>
    <!-- 45 --><ScalarVariable name="rtol" valueReference="1020" causality="parameter" variability="tunable" description="Relative tolerance of the stiff solver">
      <Real unit="1" min="1e-12" max="0.01" start="0.001"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="h_max" valueReference="1021" causality="parameter" variability="tunable" description="Largest internal solver step; 0 = automatic (a tenth of the period of the fastest hydraulic or end-stop mode)">
      <Real unit="s" min="0.0" max="1.0" start="0.0"/></ScalarVariable>
    <!-- 47 --><ScalarVariable name="A_A" valueReference="1100" causality="calculatedParameter" variability="fixed" initial="calculated" description="Piston area on side A, pi d_p^2 / 4">
      <Real unit="m2"/></ScalarVariable>
    <!-- 48 --><ScalarVariable name="A_B" valueReference="1101" causality="calculatedParameter" variability="fixed" initial="calculated" description="Annulus area on side B, pi (d_p^2 - d_r^2) / 4">
      <Real unit="m2"/></ScalarVariable>
    <!-- 49 --><ScalarVariable name="f_h0" valueReference="1102" causality="calculatedParameter" variability="fixed" initial="calculated" description="Hydraulic natural frequency at x_0 with both ports blocked, sqrt(beta (A_A^2/V_A + A_B^2/V_B) / m) / (2 pi)">
      <Real unit="Hz"/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="w_A" valueReference="113" causality="output" variability="continuous" description="TLM wave variable the cylinder sends into the line at port A, w_A = p_A_tlm + Zc_A q_A_tlm (q positive out of the cylinder), in both port modes: connect it to the c_A input of the line's other end (the valve's c_A), and that end's wave output to c_A here; the line delay is then the communication step">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="w_B" valueReference="114" causality="output" variability="continuous" description="TLM wave variable sent into the line at port B, w_B = p_B_tlm + Zc_B q_B_tlm, in both port modes (connect to the valve's c_B)">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies="1 3 4"/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies="2 5 6"/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="50" dependencies="1 3 4"/>
      <Unknown index="51" dependencies="2 5 6"/>
    </Outputs>
    <InitialUnknowns>
      <!-- No dependencies attribute: each depends on every known (inputs and parameters). -->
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
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
