<?xml version="1.0"?>
<!-- mmdyn test zoo: a three-omniwheel base (wheels at 120 deg, radius 0.06 m,
     axles radial) with a 3-joint arm: a CONTINUOUS turret (z), a PRISMATIC lift (z) and a
     revolute elbow (y). Written for mmdyn's tests; round inertias, no product. base="omni". -->
<robot name="omni_turret">
  <link name="base_link"><inertial><origin xyz="0.01 -0.02 0.15"/><mass value="12.0"/><inertia ixx="0.3" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0.5"/></inertial></link>
  <link name="wheel1_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.8"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.06" length="0.04"/></geometry></collision>
  </link>
  <joint name="wheel1_joint" type="continuous">
    <parent link="base_link"/><child link="wheel1_link"/>
    <origin xyz="0.000000 0.250000 0.06" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <link name="wheel2_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.8"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.06" length="0.04"/></geometry></collision>
  </link>
  <joint name="wheel2_joint" type="continuous">
    <parent link="base_link"/><child link="wheel2_link"/>
    <origin xyz="-0.216506 -0.125000 0.06" rpy="0 0 2.094395102393196"/><axis xyz="0 1 0"/>
  </joint>
  <link name="wheel3_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.8"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.06" length="0.04"/></geometry></collision>
  </link>
  <joint name="wheel3_joint" type="continuous">
    <parent link="base_link"/><child link="wheel3_link"/>
    <origin xyz="0.216506 -0.125000 0.06" rpy="0 0 4.188790204786391"/><axis xyz="0 1 0"/>
  </joint>
  <link name="turret_link"><inertial><origin xyz="0.02 0 0.05"/><mass value="1.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.008"/></inertial></link>
  <joint name="turret_joint" type="continuous"><parent link="base_link"/><child link="turret_link"/><origin xyz="0.05 0 0.3"/><axis xyz="0 0 1"/><limit effort="50" velocity="2"/></joint>
  <link name="lift_link"><inertial><origin xyz="0.05 0.01 0.1"/><mass value="1.2"/><inertia ixx="0.008" ixy="0" ixz="0" iyy="0.009" iyz="0" izz="0.004"/></inertial></link>
  <joint name="lift_joint" type="prismatic"><parent link="turret_link"/><child link="lift_link"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-0.2" upper="0.3" effort="50" velocity="2"/></joint>
  <link name="forearm_link"><inertial><origin xyz="0.12 0 0"/><mass value="0.7"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.006"/></inertial></link>
  <joint name="elbow_joint" type="revolute"><parent link="lift_link"/><child link="forearm_link"/><origin xyz="0.1 0 0.2"/><axis xyz="0 1 0"/><limit lower="-2.0" upper="2.0" effort="50" velocity="2"/></joint>
  <link name="tool_link"><inertial><origin xyz="0 0 0"/><mass value="0.1"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>
  <joint name="tool_joint" type="fixed"><parent link="forearm_link"/><child link="tool_link"/><origin xyz="0.25 0 0"/></joint>
</robot>
