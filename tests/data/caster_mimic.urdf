<?xml version="1.0"?>
<!-- A small differential-drive base for mmdyn's passive-joint tests: two driven wheels
     (radius 0.1 m, half-track 0.2 m) hanging from passive suspension joints (prismatic z,
     ±5 mm, no transmission, as erd's tiago_dual), one off-centred passive caster at the
     back (swivel at x = -0.3 m, trail d = 0.04 m, caster wheel radius 0.05 m), and a
     one-joint arm with a three-finger gripper: finger_b mimics finger_a (×-1, +0.1 rad),
     finger_c mimics finger_b (×0.5) — a chain that resolves onto finger_a.
     Round inertias; not a model of any product. -->
<robot name="caster_mimic">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.2"/><mass value="20.0"/><inertia ixx="0.4" ixy="0" ixz="0" iyy="0.6" iyz="0" izz="0.8"/></inertial>
  </link>

  <link name="suspension_left_link">
    <inertial><mass value="0.3"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
  </link>
  <joint name="suspension_left_joint" type="prismatic">
    <parent link="base_link"/><child link="suspension_left_link"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.005" upper="0.005" effort="100" velocity="1"/>
  </joint>
  <link name="wheel_left_link">
    <inertial><mass value="1.5"/><inertia ixx="4e-3" ixy="0" ixz="0" iyy="7.5e-3" iyz="0" izz="4e-3"/></inertial>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.04"/></geometry></collision>
  </link>
  <joint name="wheel_left_joint" type="continuous">
    <parent link="suspension_left_link"/><child link="wheel_left_link"/>
    <origin xyz="0 0.2 0.1"/><axis xyz="0 1 0"/><limit effort="10" velocity="10"/>
  </joint>

  <link name="suspension_right_link">
    <inertial><mass value="0.3"/><inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
  </link>
  <joint name="suspension_right_joint" type="prismatic">
    <parent link="base_link"/><child link="suspension_right_link"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.005" upper="0.005" effort="100" velocity="1"/>
  </joint>
  <link name="wheel_right_link">
    <inertial><mass value="1.5"/><inertia ixx="4e-3" ixy="0" ixz="0" iyy="7.5e-3" iyz="0" izz="4e-3"/></inertial>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.04"/></geometry></collision>
  </link>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="suspension_right_link"/><child link="wheel_right_link"/>
    <origin xyz="0 -0.2 0.1"/><axis xyz="0 1 0"/><limit effort="10" velocity="10"/>
  </joint>

  <link name="caster_swivel_link">
    <inertial><origin xyz="-0.02 0 0.08"/><mass value="0.4"/><inertia ixx="2e-4" ixy="0" ixz="0" iyy="3e-4" iyz="0" izz="2.5e-4"/></inertial>
  </link>
  <joint name="caster_swivel_joint" type="continuous">
    <parent link="base_link"/><child link="caster_swivel_link"/>
    <origin xyz="-0.3 0 0.12"/><axis xyz="0 0 1"/>
  </joint>
  <link name="caster_wheel_link">
    <inertial><mass value="0.25"/><inertia ixx="1.7e-4" ixy="0" ixz="0" iyy="3.1e-4" iyz="0" izz="1.7e-4"/></inertial>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.05" length="0.02"/></geometry></collision>
  </link>
  <joint name="caster_wheel_joint" type="continuous">
    <parent link="caster_swivel_link"/><child link="caster_wheel_link"/>
    <origin xyz="-0.04 0 -0.07"/><axis xyz="0 1 0"/>
  </joint>

  <link name="arm_link">
    <inertial><origin xyz="0.15 0 0"/><mass value="2.0"/><inertia ixx="2e-3" ixy="0" ixz="0" iyy="1.5e-2" iyz="0" izz="1.5e-2"/></inertial>
  </link>
  <joint name="arm_joint" type="revolute">
    <parent link="base_link"/><child link="arm_link"/>
    <origin xyz="0.1 0 0.45"/><axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="30" velocity="2"/>
  </joint>
  <link name="finger_a_link">
    <inertial><origin xyz="0.03 0 0"/><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="3e-5" iyz="0" izz="3e-5"/></inertial>
  </link>
  <joint name="finger_a_joint" type="revolute">
    <parent link="arm_link"/><child link="finger_a_link"/>
    <origin xyz="0.3 0.02 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="2" velocity="2"/>
  </joint>
  <link name="finger_b_link">
    <inertial><origin xyz="0.03 0 0"/><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="3e-5" iyz="0" izz="3e-5"/></inertial>
  </link>
  <joint name="finger_b_joint" type="revolute">
    <parent link="arm_link"/><child link="finger_b_link"/>
    <origin xyz="0.3 -0.02 0"/><axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="2" velocity="2"/>
    <mimic joint="finger_a_joint" multiplier="-1" offset="0.1"/>
  </joint>
  <link name="finger_c_link">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.05"/><inertia ixx="5e-6" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="finger_c_joint" type="revolute">
    <parent link="finger_b_link"/><child link="finger_c_link"/>
    <origin xyz="0.06 0 0"/><axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="2" velocity="2"/>
    <mimic joint="finger_b_joint" multiplier="0.5"/>
  </joint>
</robot>
