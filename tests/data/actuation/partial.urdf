<?xml version="1.0"?>
<!-- mmdyn test package (tests/test_actuation.py): a differential base with a small arm -->
<robot name="partial">
  <link name="base_link">
    <inertial><mass value="10.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="wheel_left_link">
    <inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><collision><geometry><cylinder radius="0.1" length="0.05"/></geometry></collision>
  </link>
  <link name="wheel_right_link">
    <inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><collision><geometry><cylinder radius="0.1" length="0.05"/></geometry></collision>
  </link>
  <link name="link1">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="link2">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="finger_a_link">
    <inertial><mass value="0.1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="finger_b_link">
    <inertial><mass value="0.1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/><child link="wheel_left_link"/>
    <origin xyz="0 0.2 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit effort="5" velocity="10"/>
  </joint>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/><child link="wheel_right_link"/>
    <origin xyz="0 -0.2 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit effort="5" velocity="10"/>
  </joint>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/><dynamics damping="0.5" friction="0.2"/>
  </joint>
  <joint name="joint2" type="prismatic">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0.1 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.2" upper="0.2" effort="100" velocity="1"/><dynamics damping="2.0"/>
  </joint>
  <joint name="finger_a_joint" type="revolute">
    <parent link="link2"/><child link="finger_a_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="4" velocity="1"/>
  </joint>
  <joint name="finger_b_joint" type="revolute">
    <parent link="link2"/><child link="finger_b_link"/>
    <origin xyz="0.1 0.05 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="4" velocity="1"/><mimic joint="finger_a_joint" multiplier="2" offset="0"/>
  </joint>
  <transmission name="wheel_left_joint_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wheel_left_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="wheel_left_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <transmission name="wheel_right_joint_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="wheel_right_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="wheel_right_joint_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
</robot>
