<?xml version="1.0" encoding="UTF-8"?>
<!-- The one source of truth for the supply FMU's variables. build.rs (through the shared
     generator crates/md-codegen) generates the Rust variable table, Parameters, Inputs and
     Outputs from it; value references, once published, stay. -->
<fmiModelDescription fmiVersion="2.0" modelName="HydraulicSupply"
  guid="{7f2d4c1a-93b8-4e65-a0d7-5b18c3e96f24}"
  description="Hydraulic supply: a fixed-displacement pump with leakage into its outlet volume, a relief valve to tank, and a pressure line (laminar resistance of the hose plus a filter resistance, the oil column's inertance) to the consumer's P port with the line's volume there; the consumer's flow in, its supply pressure out"
  author="servovalve-fmu developers" version="0.1.0" license="MIT OR Apache-2.0"
  generationTool="servovalve-fmu md-codegen" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="supply" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/><DisplayUnit name="bar" factor="1e-5"/></Unit>
    <Unit name="m3/s"><BaseUnit m="3" s="-1"/><DisplayUnit name="l/min" factor="60000"/></Unit>
    <Unit name="m3/(s.Pa)"><BaseUnit kg="-1" m="4" s="1"/><DisplayUnit name="(l/min)/bar" factor="6e9"/></Unit>
    <Unit name="Pa.s/m3"><BaseUnit kg="1" m="-4" s="-1"/><DisplayUnit name="bar/(l/min)" factor="1.6666666666666667e-10"/></Unit>
    <Unit name="kg/m4"><BaseUnit kg="1" m="-4"/></Unit>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="mm" factor="1000"/></Unit>
    <Unit name="m2/s"><BaseUnit m="2" s="-1"/></Unit>
    <Unit name="m3"><BaseUnit m="3"/><DisplayUnit name="cm3" factor="1e6"/><DisplayUnit name="l" factor="1e3"/></Unit>
    <Unit name="kg/m3"><BaseUnit kg="1" m="-3"/></Unit>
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
    <!-- 1 --><ScalarVariable name="q_S" valueReference="1" causality="input" variability="continuous" description="Flow drawn by the consumer at the outlet (connect the servovalve's output q_S here), positive out of the supply, used when port_mode = 0">
      <Real unit="m3/s" displayUnit="l/min" min="-1.0" max="1.0" start="0.0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="p_S" valueReference="100" causality="output" variability="continuous" description="Pressure at the outlet, the consumer's supply pressure (connect to the servovalve's input p_S), absolute">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="p_P" valueReference="101" causality="output" variability="continuous" description="Pressure at the pump outlet and relief valve, absolute">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="q_l" valueReference="102" causality="output" variability="continuous" description="Flow in the pressure line from the pump to the outlet">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="q_rv" valueReference="103" causality="output" variability="continuous" description="Flow through the relief valve to tank">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="q_pump" valueReference="104" causality="output" variability="continuous" description="Pump delivery after its internal leakage, Q_p - C_pl (p_P - p_T)">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="relief_open" valueReference="120" causality="output" variability="discrete" description="True while the relief valve passes more than 1 % of the pump's displacement flow">
      <Boolean/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="init_mode" valueReference="2000" causality="parameter" variability="fixed" description="1: start in the steady state for the start value of q_S (relief balance, line flow q_S), or with port_mode = 1 for the draw (p_S - c_S)/Zc_S that the start values of c_S and Zc_S give; 0: start at p_P0 = p_S0 with the line at rest">
      <Integer min="0" max="1" start="1"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="Q_p" valueReference="1000" causality="parameter" variability="tunable" description="Pump displacement flow (displacement times speed). Estimate.">
      <Real unit="m3/s" displayUnit="l/min" min="0.0" max="1.0" start="0.0005"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="C_pl" valueReference="1001" causality="parameter" variability="tunable" description="Pump internal leakage conductance, C_pl (p_P - p_T). Estimate.">
      <Real unit="m3/(s.Pa)" displayUnit="(l/min)/bar" min="0.0" max="1e-08" start="1e-13"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="V_P" valueReference="1002" causality="parameter" variability="fixed" description="Oil volume at the pump outlet (pump, relief block). Estimate.">
      <Real unit="m3" displayUnit="cm3" min="1e-09" max="1.0" start="0.0001"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="p_cr" valueReference="1003" causality="parameter" variability="tunable" description="Relief valve cracking pressure, absolute (200 bar gauge)">
      <Real unit="Pa" displayUnit="bar" min="100000.0" max="1000000000.0" start="20100000.0"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="K_rv" valueReference="1004" causality="parameter" variability="tunable" description="Relief valve flow gradient above cracking (pressure override: 10 bar for 30 l/min). Estimate.">
      <Real unit="m3/(s.Pa)" displayUnit="(l/min)/bar" min="1e-14" max="1e-06" start="5e-10"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="dp_rv" valueReference="1005" causality="parameter" variability="fixed" description="Pressure width over which the relief valve's opening is rounded (its flow at cracking is K_rv dp_rv / 2)">
      <Real unit="Pa" displayUnit="bar" min="1.0" max="10000000.0" start="10000.0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="L_l" valueReference="1006" causality="parameter" variability="fixed" description="Length of the pressure line (hose) from the pump to the consumer">
      <Real unit="m" min="0.001" max="1000.0" start="1.0"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="d_l" valueReference="1007" causality="parameter" variability="fixed" description="Inner diameter of the pressure line">
      <Real unit="m" displayUnit="mm" min="0.0005" max="1.0" start="0.01"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="R_f" valueReference="1008" causality="parameter" variability="tunable" description="Further linear resistance in the line (pressure filter, fittings): 1 bar at 30 l/min. Estimate.">
      <Real unit="Pa.s/m3" displayUnit="bar/(l/min)" min="0.0" max="1e+14" start="200000000.0"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="V_S0" valueReference="1009" causality="parameter" variability="fixed" description="Oil volume at the outlet besides the line's own (manifold, valve P port). Estimate.">
      <Real unit="m3" displayUnit="cm3" min="0.0" max="1.0" start="2e-05"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="rho" valueReference="1010" causality="parameter" variability="fixed" description="Oil density">
      <Real unit="kg/m3" min="100.0" max="2000.0" start="850.0"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="nu" valueReference="1011" causality="parameter" variability="fixed" description="Kinematic viscosity of the oil (ISO VG 32 at 40 degC)">
      <Real unit="m2/s" min="1e-07" max="0.01" start="3.2e-05"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="beta" valueReference="1012" causality="parameter" variability="fixed" description="Effective bulk modulus of the oil in the volumes (hose compliance included). Estimate.">
      <Real unit="Pa" displayUnit="bar" min="10000000.0" max="10000000000.0" start="1200000000.0"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="p_T" valueReference="1013" causality="parameter" variability="tunable" description="Tank pressure (relief valve and pump leakage outlet), absolute">
      <Real unit="Pa" displayUnit="bar" min="0.0" max="10000000.0" start="100000.0"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="p_vap" valueReference="1014" causality="parameter" variability="tunable" description="Absolute vapour pressure of the oil: a draining volume stops there. Estimate.">
      <Real unit="Pa" displayUnit="bar" min="0.0" max="100000.0" start="3000.0"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="p_max" valueReference="1015" causality="parameter" variability="tunable" description="Largest credible pressure (proof pressure): a step ending above it is discarded as non-physical. Estimate.">
      <Real unit="Pa" displayUnit="bar" min="1000000.0" max="10000000000.0" start="100000000.0"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="p_P0" valueReference="1016" causality="parameter" variability="fixed" description="Initial pressure of both volumes, absolute, used when init_mode = 0">
      <Real unit="Pa" displayUnit="bar" min="0.0" max="1000000000.0" start="20100000.0"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="rtol" valueReference="1017" causality="parameter" variability="tunable" description="Relative tolerance of the stiff solver">
      <Real unit="1" min="1e-12" max="0.01" start="0.001"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="h_max" valueReference="1018" causality="parameter" variability="tunable" description="Largest internal solver step; 0 = automatic (a tenth of the period of the line's oscillation)">
      <Real unit="s" min="0.0" max="1.0" start="0.0"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="R_l" valueReference="1100" causality="calculatedParameter" variability="fixed" initial="calculated" description="Linear resistance of the line: laminar hose friction 128 rho nu L_l / (pi d_l^4) plus R_f">
      <Real unit="Pa.s/m3" displayUnit="bar/(l/min)"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="I_l" valueReference="1101" causality="calculatedParameter" variability="fixed" initial="calculated" description="Inertance of the line's oil column, rho L_l / A_l">
      <Real unit="kg/m4"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="V_S" valueReference="1102" causality="calculatedParameter" variability="fixed" initial="calculated" description="Oil volume at the outlet: the line's A_l L_l plus V_S0">
      <Real unit="m3" displayUnit="cm3"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="f_l" valueReference="1103" causality="calculatedParameter" variability="fixed" initial="calculated" description="Natural frequency of the line's oil column on the outlet volume, 1 / (2 pi sqrt(I_l V_S / beta))">
      <Real unit="Hz"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="port_mode" valueReference="2001" causality="parameter" variability="fixed" description="Outlet port: 0 (default) the flow q_S in, the pressure p_S out (the servovalve's complementary causality); 1 a TLM port (c_S, Zc_S in; p_S_tlm, q_S_tlm, w_S out, Hopsan convention, as the valve's and the cylinder's TLM ports): the flow out of the outlet volume is (p_S - c_S) / Zc_S inside the stiff solver">
      <Integer min="0" max="1" start="0"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="c_S" valueReference="2" causality="input" variability="continuous" description="TLM wave variable at the outlet (Hopsan convention: p_S_tlm = c_S + Zc_S q_S_tlm, q positive out of the supply), used when port_mode = 1: connect the valve's w_S here">
      <Real unit="Pa" displayUnit="bar" min="-10000000000.0" max="10000000000.0" start="21100000.0"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="Zc_S" valueReference="3" causality="input" variability="continuous" description="TLM characteristic impedance of the line at the outlet, used when port_mode = 1 (the same value at both ends of the line)">
      <Real unit="Pa.s/m3" displayUnit="bar/(l/min)" min="1000.0" max="1e+16" start="10000000000.0"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="p_S_tlm" valueReference="105" causality="output" variability="continuous" description="TLM outlet pressure (the outlet volume's pressure p_S), in both port modes">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="q_S_tlm" valueReference="106" causality="output" variability="continuous" description="TLM outlet flow, positive OUT of the supply (Hopsan convention): (p_S - c_S)/Zc_S when port_mode = 1, q_S when port_mode = 0">
      <Real unit="m3/s" displayUnit="l/min"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="w_S" valueReference="107" causality="output" variability="continuous" description="TLM wave variable the supply sends into the line at its outlet, w_S = p_S_tlm + Zc_S q_S_tlm, in both port modes: connect it to the valve's c_S, and the valve's w_S to c_S here; the line delay is then the communication step">
      <Real unit="Pa" displayUnit="bar"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies="1 33 34"/>
      <Unknown index="37" dependencies="1 33 34"/>
    </Outputs>
    <InitialUnknowns>
      <!-- No dependencies attribute: each depends on every known (inputs and parameters). -->
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
