<?xml version="1.0"?>
<!-- A (1,1) tricycle with a 2-joint arm, for mmdyn's tests (9 DOF: planar base 3, rear wheels 2,
     front steer 1, front wheel 1, arm 2).  Rear fixed axle on the base frame's y axis (two
     wheels, radius 0.12 m, track 0.5 m); one steered front wheel (radius 0.1 m) 0.6 m ahead, its
     vertical steer axis through the wheel centre and the contact point (zero offset).  The base
     frame base_link sits on the ground plane.  Round inertias, not a model of any product.
     Load it with base="steered". -->
<robot name="tricycle_arm">
  <link name="base_link">
    <inertial>
      <origin xyz="0.25 0 0.25" rpy="0 0 0"/>
      <mass value="20.0"/>
      <inertia ixx="0.4" ixy="0" ixz="0" iyy="0.8" iyz="0" izz="1.0"/>
    </inertial>
    <collision><origin xyz="0.25 0 0.25"/><geometry><box size="0.8 0.45 0.2"/></geometry></collision>
  </link>

  <link name="rear_left_wheel_link">
    <inertial><mass value="1.5"/><inertia ixx="0.006" ixy="0" ixz="0" iyy="0.0108" iyz="0" izz="0.006"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.12" length="0.05"/></geometry></collision>
  </link>
  <joint name="rear_left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="rear_left_wheel_link"/>
    <origin xyz="0 0.25 0.12"/><axis xyz="0 1 0"/>
  </joint>
  <link name="rear_right_wheel_link">
    <inertial><mass value="1.5"/><inertia ixx="0.006" ixy="0" ixz="0" iyy="0.0108" iyz="0" izz="0.006"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.12" length="0.05"/></geometry></collision>
  </link>
  <joint name="rear_right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="rear_right_wheel_link"/>
    <origin xyz="0 -0.25 0.12"/><axis xyz="0 -1 0"/>
  </joint>

  <!-- the steering fork: a vertical revolute joint through the front wheel's centre -->
  <link name="front_steer_link">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.8"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.003"/></inertial>
  </link>
  <joint name="front_steer_joint" type="revolute">
    <parent link="base_link"/><child link="front_steer_link"/>
    <origin xyz="0.6 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1.4" upper="1.4" effort="20" velocity="3"/>
  </joint>
  <link name="front_wheel_link">
    <inertial><mass value="1.0"/><inertia ixx="0.0027" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.0027"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.04"/></geometry></collision>
  </link>
  <joint name="front_wheel_joint" type="continuous">
    <parent link="front_steer_link"/><child link="front_wheel_link"/>
    <origin xyz="0 0 0"/><axis xyz="0 1 0"/>
  </joint>

  <link name="arm_base_link">
    <inertial><origin xyz="0 0 0.05"/><mass value="1.5"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.003"/></inertial>
  </link>
  <joint name="arm_pan_joint" type="revolute">
    <parent link="base_link"/><child link="arm_base_link"/>
    <origin xyz="0.2 0 0.35"/><axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="40" velocity="2"/>
  </joint>
  <link name="arm_link">
    <inertial><origin xyz="0.2 0 0"/><mass value="1.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.017" iyz="0" izz="0.017"/></inertial>
  </link>
  <joint name="arm_lift_joint" type="revolute">
    <parent link="arm_base_link"/><child link="arm_link"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="40" velocity="2"/>
  </joint>
  <link name="tool_link"/>
  <joint name="tool_joint" type="fixed">
    <parent link="arm_link"/><child link="tool_link"/>
    <origin xyz="0.4 0 0"/>
  </joint>
</robot>
