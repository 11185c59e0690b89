<ParameterList>

  <Parameter name="Verbose" type="bool" value="false"/>
  <Parameter name="Multiphysics" type="int" value="1"/>

  <ParameterList name="Discretization">
	<Parameter name="Type" type="string" value="PdQuickGrid" />
	<Parameter name="NeighborhoodType" type="string" value="Spherical"/>
	<ParameterList name="TensorProduct3DMeshGenerator">
	  <Parameter name="Type" type="string" value="PdQuickGrid"/>
	  <Parameter name="X Origin" type="double" value="-1.5"/>
	  <Parameter name="Y Origin" type="double" value="-1.0"/>
	  <Parameter name="Z Origin" type="double" value="-1.0"/>
	  <Parameter name="X Length" type="double" value="3.0"/>
	  <Parameter name="Y Length" type="double" value="2.0"/>
	  <Parameter name="Z Length" type="double" value="2.0"/>
	  <Parameter name="Number Points X" type="int" value="3"/>
	  <Parameter name="Number Points Y" type="int" value="2"/>
	  <Parameter name="Number Points Z" type="int" value="2"/>
	</ParameterList>
  </ParameterList>

  <ParameterList name="Materials">
	<ParameterList name="My Multiphysics Elastic Material">
	  <Parameter name="Material Model" type="string" value="Multiphysics Elastic"/>
	  <Parameter name="Density" type="double" value="7800.0"/>
	  <Parameter name="Bulk Modulus" type="double" value="130.0e9"/>
	  <Parameter name="Shear Modulus" type="double" value="78.0e9"/>
	  <Parameter name="Multiphysics" type="int" value="1"/>
	  <Parameter name="Apply Automatic Differentiation Jacobian" type="bool" value="true"/>
	  <Parameter name="Permeability" type="double" value="1.e-12"/>
	  <Parameter name="Fluid density" type="double" value="1.e-9"/>
	  <Parameter name="Fluid dynamic viscosity" type="double" value="1.e-8"/>
	  <Parameter name="Fluid compressibility" type="double" value="1.e-9"/>
	  <Parameter name="Fluid Reynolds viscosity temperature effect" type="double" value="0.0"/>
	  <Parameter name="Fluid linear thermal expansion" type="double" value="0.0"/>
	  <Parameter name="Permeability curve inflection damage" type="double" value=".10"/>
	  <Parameter name="Max permeability" type="double" value="1.0"/>
	  <Parameter name="Permeability alpha" type="double" value=".25"/>
	</ParameterList>
  </ParameterList>

  <ParameterList name="Blocks">
	<ParameterList name="My Group of Blocks">
	  <Parameter name="Block Names" type="string" value="block_1"/>
	  <Parameter name="Material" type="string" value="My Multiphysics Elastic Material"/>
      <Parameter name="Horizon" type="double" value="1.75"/>
	</ParameterList>
  </ParameterList>

  <ParameterList name="Boundary Conditions">
	<Parameter name="Min X Node Set" type="string" value="1 4 7 10"/>
	<Parameter name="Max X Node Set" type="string" value="3 6 9 12"/>
	<Parameter name="Y Axis Node Set" type="string" value="1 4"/>
	<Parameter name="Z Axis Node Set" type="string" value="1 7"/>
	<ParameterList name="Prescribed Displacement Min X Face">
	  <Parameter name="Type" type="string" value="Prescribed Displacement"/>
	  <Parameter name="Node Set" type="string" value="Min X Node Set"/>
	  <Parameter name="Coordinate" type="string" value="x"/>
	  <Parameter name="Value" type="string" value="0.0"/>
	</ParameterList>
	<ParameterList name="Prescribed Force Max X Face">
	  <Parameter name="Type" type="string" value="Body Force"/>
	  <Parameter name="Node Set" type="string" value="Max X Node Set"/>
	  <Parameter name="Coordinate" type="string" value="x"/>
	  <Parameter name="Value" type="string" value="-0.1*t/0.00005"/>
	</ParameterList>
	<ParameterList name="Prescribed Pressure Min X Face">
	  <Parameter name="Type" type="string" value="Prescribed Fluid Pressure U"/>
	  <Parameter name="Node Set" type="string" value="Min X Node Set"/>
	  <Parameter name="Coordinate" type="string" value="x"/>
	  <Parameter name="Value" type="string" value="0.1*t/0.00005"/>
	</ParameterList>
	<ParameterList name="Prescribed Pressure Max X Face">
	  <Parameter name="Type" type="string" value="Prescribed Fluid Pressure U"/>
	  <Parameter name="Node Set" type="string" value="Max X Node Set"/>
	  <Parameter name="Coordinate" type="string" value="x"/>
	  <Parameter name="Value" type="string" value="0.0"/>
	</ParameterList>
	<ParameterList name="Prescribed Displacement Y Axis">
	  <Parameter name="Type" type="string" value="Prescribed Displacement"/>
	  <Parameter name="Node Set" type="string" value="Y Axis Node Set"/>
	  <Parameter name="Coordinate" type="string" value="z"/>
	  <Parameter name="Value" type="string" value="0.0"/>
	</ParameterList>
	<ParameterList name="Prescribed Displacement Z Axis">
	  <Parameter name="Type" type="string" value="Prescribed Displacement"/>
	  <Parameter name="Node Set" type="string" value="Z Axis Node Set"/>
	  <Parameter name="Coordinate" type="string" value="y"/>
	  <Parameter name="Value" type="string" value="0.0"/>
	</ParameterList>
  </ParameterList>

  <ParameterList name="Solver">
	<Parameter name="Verbose" type="bool" value="false"/>
	<Parameter name="Initial Time" type="double" value="0.0"/>
	<Parameter name="Final Time" type="double" value="0.00005"/>
	<ParameterList name="QuasiStatic">
	  <Parameter name="Number of Load Steps" type="int" value="20"/>
	  <Parameter name="Absolute Tolerance" type="double" value="1.0e-2"/>
	  <Parameter name="Maximum Solver Iterations" type="int" value="10"/>
	</ParameterList>
  </ParameterList>

  <ParameterList name="Output">
	<Parameter name="Output File Type" type="string" value="ExodusII"/>
	<Parameter name="Output Format" type="string" value="BINARY"/>
	<Parameter name="Output Filename" type="string" value="Multiphysics_QS_3x2x2"/>
	<Parameter name="Output Frequency" type="int" value="1"/>
	<Parameter name="Parallel Write" type="bool" value="true"/>
	<ParameterList name="Output Variables">
	  <Parameter name="Displacement" type="bool" value="true"/>
	  <Parameter name="Velocity" type="bool" value="true"/>
	  <Parameter name="Element_Id" type="bool" value="true"/>
	  <Parameter name="Proc_Num" type="bool" value="true"/>
	  <Parameter name="Dilatation" type="bool" value="true"/>
	  <Parameter name="Force_Density" type="bool" value="true"/>
	  <Parameter name="Weighted_Volume" type="bool" value="true"/>
	  <Parameter name="Fluid_Pressure_U" type="bool" value="true"/>
	  <Parameter name="Flux_Density" type="bool" value="true"/>
	</ParameterList>
  </ParameterList>

</ParameterList>
