<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated from servo_position_tlm/SystemStructure.ssd and its .ssv files by tools/systems.py export: do not edit. -->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>0.0001</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="valve" source="resources/servovalve.fmu" stepSize="0.0001">
      <InitialValues>
        <InitialValue variable="port_mode"><Integer value="2"/></InitialValue>
        <InitialValue variable="p_T"><Real value="100000.0"/></InitialValue>
        <InitialValue variable="u_cmd"><Real value="0.0"/></InitialValue>
        <InitialValue variable="c_T"><Real value="100000.0"/></InitialValue>
        <InitialValue variable="Zc_T"><Real value="1000000.0"/></InitialValue>
        <InitialValue variable="Zc_A"><Real value="20000000000.0"/></InitialValue>
        <InitialValue variable="Zc_B"><Real value="20000000000.0"/></InitialValue>
        <InitialValue variable="Zc_S"><Real value="13000000000.0"/></InitialValue>
        <InitialValue variable="c_A"><Real value="10600195.998496968"/></InitialValue>
        <InitialValue variable="c_B"><Real value="10953466.461057093"/></InitialValue>
        <InitialValue variable="c_S"><Real value="21285568.14576722"/></InitialValue>
      </InitialValues>
    </Simulator>
    <Simulator name="cylinder" source="resources/cylinder.fmu" stepSize="0.0001">
      <InitialValues>
        <InitialValue variable="port_mode"><Integer value="1"/></InitialValue>
        <InitialValue variable="x_0"><Real value="0.1"/></InitialValue>
        <InitialValue variable="p_A0"><Real value="10600000.0"/></InitialValue>
        <InitialValue variable="init_mode"><Integer value="1"/></InitialValue>
        <InitialValue variable="F_L"><Real value="3000.0"/></InitialValue>
        <InitialValue variable="Zc_A"><Real value="20000000000.0"/></InitialValue>
        <InitialValue variable="Zc_B"><Real value="20000000000.0"/></InitialValue>
        <InitialValue variable="c_A"><Real value="10599804.001503035"/></InitialValue>
        <InitialValue variable="c_B"><Real value="10947002.481933769"/></InitialValue>
      </InitialValues>
    </Simulator>
    <Simulator name="supply" source="resources/supply.fmu" stepSize="0.0001">
      <InitialValues>
        <InitialValue variable="port_mode"><Integer value="1"/></InitialValue>
        <InitialValue variable="init_mode"><Integer value="1"/></InitialValue>
        <InitialValue variable="Zc_S"><Real value="13000000000.0"/></InitialValue>
        <InitialValue variable="c_S"><Real value="20823938.40841987"/></InitialValue>
      </InitialValues>
    </Simulator>
    <Simulator name="controller" source="resources/controller.fmu" stepSize="0.0001">
      <InitialValues>
        <InitialValue variable="ref_mode"><Integer value="1"/></InitialValue>
        <InitialValue variable="K_p"><Real value="1000.0"/></InitialValue>
        <InitialValue variable="K_i"><Real value="5000.0"/></InitialValue>
        <InitialValue variable="u_max"><Real value="10.0"/></InitialValue>
        <InitialValue variable="x_ref0"><Real value="0.1"/></InitialValue>
        <InitialValue variable="dx_ref"><Real value="0.02"/></InitialValue>
        <InitialValue variable="t_ref"><Real value="0.01"/></InitialValue>
        <InitialValue variable="T_ref"><Real value="0.02"/></InitialValue>
        <InitialValue variable="x_p"><Real value="0.1"/></InitialValue>
      </InitialValues>
    </Simulator>
  </Simulators>
  <Connections>
    <VariableConnection><Variable simulator="valve" name="w_A"/><Variable simulator="cylinder" name="c_A"/></VariableConnection>
    <VariableConnection><Variable simulator="cylinder" name="w_A"/><Variable simulator="valve" name="c_A"/></VariableConnection>
    <VariableConnection><Variable simulator="valve" name="w_B"/><Variable simulator="cylinder" name="c_B"/></VariableConnection>
    <VariableConnection><Variable simulator="cylinder" name="w_B"/><Variable simulator="valve" name="c_B"/></VariableConnection>
    <VariableConnection><Variable simulator="valve" name="w_S"/><Variable simulator="supply" name="c_S"/></VariableConnection>
    <VariableConnection><Variable simulator="supply" name="w_S"/><Variable simulator="valve" name="c_S"/></VariableConnection>
    <VariableConnection><Variable simulator="cylinder" name="x_p"/><Variable simulator="controller" name="x_p"/></VariableConnection>
    <VariableConnection><Variable simulator="controller" name="u_cmd"/><Variable simulator="valve" name="u_cmd"/></VariableConnection>
  </Connections>
</OspSystemStructure>
