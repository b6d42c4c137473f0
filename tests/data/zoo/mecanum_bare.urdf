<?xml version="1.0"?>
<!-- mmdyn test zoo: four wheels at the corners (wheelbase 0.5 m, track 0.4 m, radius
     0.07 m) and no arm: load with base="mecanum" or "mecanum_o". Written for mmdyn's tests. -->
<robot name="mecanum_bare">
  <link name="base_link"><inertial><origin xyz="0.01 -0.02 0.15"/><mass value="15.0"/><inertia ixx="0.3" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0.5"/></inertial></link>
  <link name="front_left_wheel_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.8"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.07" length="0.04"/></geometry></collision>
  </link>
  <joint name="front_left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="front_left_wheel_link"/>
    <origin xyz="0.250000 0.200000 0.07" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <link name="front_right_wheel_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.8"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.07" length="0.04"/></geometry></collision>
  </link>
  <joint name="front_right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="front_right_wheel_link"/>
    <origin xyz="0.250000 -0.200000 0.07" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <link name="rear_left_wheel_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.8"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.07" length="0.04"/></geometry></collision>
  </link>
  <joint name="rear_left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="rear_left_wheel_link"/>
    <origin xyz="-0.250000 0.200000 0.07" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <link name="rear_right_wheel_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.8"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.07" length="0.04"/></geometry></collision>
  </link>
  <joint name="rear_right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="rear_right_wheel_link"/>
    <origin xyz="-0.250000 -0.200000 0.07" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>
</robot>
