<?xml version="1.0"?>
<!-- mmdyn test package (tests/test_real_robots.py): a mecanum base whose wheels each hang under a
     zero-trail vertical continuous swivel (as youBot's description has them, for Gazebo), with a
     one-joint arm. The wheels and the arm have transmissions; the swivels none (the test adds them). -->
<robot name="swivel_mecanum">
  <link name="base_link">
    <inertial><mass value="20.0"/><inertia ixx="0.5" ixy="0" ixz="0" iyy="0.6" iyz="0" izz="0.8"/></inertial>
  </link>
  <link name="pivot_fl_link">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <joint name="pivot_fl_joint" type="continuous">
    <parent link="base_link"/><child link="pivot_fl_link"/>
    <origin xyz="0.25 0.18 -0.03" rpy="0 0 0"/><axis xyz="0 0 1"/><limit effort="30" velocity="10"/>
  </joint>
  <link name="wheel_fl_link">
    <inertial><mass value="1.0"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.05" length="0.04"/></geometry></collision>
  </link>
  <joint name="wheel_fl_joint" type="continuous">
    <parent link="pivot_fl_link"/><child link="wheel_fl_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit effort="30" velocity="10"/>
  </joint>
  <transmission name="wheel_fl_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="wheel_fl_joint"><hardwareInterface>hardware_interface/VelocityJointInterface</hardwareInterface></joint>
    <actuator name="wheel_fl_motor"><mechanicalReduction>20</mechanicalReduction></actuator>
  </transmission>
  <link name="pivot_fr_link">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <joint name="pivot_fr_joint" type="continuous">
    <parent link="base_link"/><child link="pivot_fr_link"/>
    <origin xyz="0.25 -0.18 -0.03" rpy="0 0 0"/><axis xyz="0 0 1"/><limit effort="30" velocity="10"/>
  </joint>
  <link name="wheel_fr_link">
    <inertial><mass value="1.0"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.05" length="0.04"/></geometry></collision>
  </link>
  <joint name="wheel_fr_joint" type="continuous">
    <parent link="pivot_fr_link"/><child link="wheel_fr_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit effort="30" velocity="10"/>
  </joint>
  <transmission name="wheel_fr_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="wheel_fr_joint"><hardwareInterface>hardware_interface/VelocityJointInterface</hardwareInterface></joint>
    <actuator name="wheel_fr_motor"><mechanicalReduction>20</mechanicalReduction></actuator>
  </transmission>
  <link name="pivot_bl_link">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <joint name="pivot_bl_joint" type="continuous">
    <parent link="base_link"/><child link="pivot_bl_link"/>
    <origin xyz="-0.25 0.18 -0.03" rpy="0 0 0"/><axis xyz="0 0 1"/><limit effort="30" velocity="10"/>
  </joint>
  <link name="wheel_bl_link">
    <inertial><mass value="1.0"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.05" length="0.04"/></geometry></collision>
  </link>
  <joint name="wheel_bl_joint" type="continuous">
    <parent link="pivot_bl_link"/><child link="wheel_bl_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit effort="30" velocity="10"/>
  </joint>
  <transmission name="wheel_bl_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="wheel_bl_joint"><hardwareInterface>hardware_interface/VelocityJointInterface</hardwareInterface></joint>
    <actuator name="wheel_bl_motor"><mechanicalReduction>20</mechanicalReduction></actuator>
  </transmission>
  <link name="pivot_br_link">
    <inertial><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>
  </link>
  <joint name="pivot_br_joint" type="continuous">
    <parent link="base_link"/><child link="pivot_br_link"/>
    <origin xyz="-0.25 -0.18 -0.03" rpy="0 0 0"/><axis xyz="0 0 1"/><limit effort="30" velocity="10"/>
  </joint>
  <link name="wheel_br_link">
    <inertial><mass value="1.0"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.05" length="0.04"/></geometry></collision>
  </link>
  <joint name="wheel_br_joint" type="continuous">
    <parent link="pivot_br_link"/><child link="wheel_br_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit effort="30" velocity="10"/>
  </joint>
  <transmission name="wheel_br_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="wheel_br_joint"><hardwareInterface>hardware_interface/VelocityJointInterface</hardwareInterface></joint>
    <actuator name="wheel_br_motor"><mechanicalReduction>20</mechanicalReduction></actuator>
  </transmission>
  <link name="arm_link">
    <inertial><origin xyz="0.1 0 0"/><mass value="1.0"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="arm_joint" type="revolute">
    <parent link="base_link"/><child link="arm_link"/>
    <origin xyz="0.1 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="10" velocity="2"/>
  </joint>
  <transmission name="arm_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="arm_joint"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="arm_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
</robot>
