<?xml version="1.0"?>
<!-- A (1,2) zero-offset swerve base with three steered wheels, for mmdyn's tests (9 DOF: planar
     base 3, and per wheel a vertical continuous steer joint through the wheel centre and contact
     point, and the wheel's spin joint).  Wheels (radius 0.08 m) 0.35 m from the centre at 0°,
     120° and 240°; two steer axes point down (mmdyn must not care).  Round inertias, not a model
     of any product.  Load it with base="swerve". -->
<robot name="swerve3">
  <link name="base_link">
    <inertial><origin xyz="0.02 0.01 0.2"/><mass value="18.0"/><inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.9"/></inertial>
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.4" length="0.15"/></geometry></collision>
  </link>
  <link name="front_steer_link">
    <inertial><origin xyz="0 0 0.04"/><mass value="0.9"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0025"/></inertial>
  </link>
  <joint name="front_steer_joint" type="continuous">
    <parent link="base_link"/><child link="front_steer_link"/>
    <origin xyz="0.350000 0.000000 0.08"/><axis xyz="0 0 -1"/>
  </joint>
  <link name="front_wheel_link">
    <inertial><mass value="0.7"/><inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.00224" iyz="0" izz="0.0012"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.08" length="0.04"/></geometry></collision>
  </link>
  <joint name="front_wheel_joint" type="continuous">
    <parent link="front_steer_link"/><child link="front_wheel_link"/>
    <origin xyz="0 0 0" rpy="0 0 0.0"/><axis xyz="0 1 0"/>
  </joint>
  <link name="left_steer_link">
    <inertial><origin xyz="0 0 0.04"/><mass value="0.9"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0025"/></inertial>
  </link>
  <joint name="left_steer_joint" type="continuous">
    <parent link="base_link"/><child link="left_steer_link"/>
    <origin xyz="-0.175000 0.303109 0.08"/><axis xyz="0 0 1"/>
  </joint>
  <link name="left_wheel_link">
    <inertial><mass value="0.7"/><inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.00224" iyz="0" izz="0.0012"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.08" length="0.04"/></geometry></collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="left_steer_link"/><child link="left_wheel_link"/>
    <origin xyz="0 0 0" rpy="0 0 0.3"/><axis xyz="0 -1 0"/>
  </joint>
  <link name="right_steer_link">
    <inertial><origin xyz="0 0 0.04"/><mass value="0.9"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0025"/></inertial>
  </link>
  <joint name="right_steer_joint" type="continuous">
    <parent link="base_link"/><child link="right_steer_link"/>
    <origin xyz="-0.175000 -0.303109 0.08"/><axis xyz="0 0 -1"/>
  </joint>
  <link name="right_wheel_link">
    <inertial><mass value="0.7"/><inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.00224" iyz="0" izz="0.0012"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.08" length="0.04"/></geometry></collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="right_steer_link"/><child link="right_wheel_link"/>
    <origin xyz="0 0 0" rpy="0 0 0.6"/><axis xyz="0 1 0"/>
  </joint>
</robot>
