<?xml version="1.0"?>
<!-- mmdyn test zoo: a differential base (two coaxial wheels, radius 0.08 m, track 0.4 m)
     with two arms of different depths: left = one continuous joint (z) ending at
     left_tool_link; right = a prismatic slide and a revolute joint ending at right_tool_link
     (deeper: the end-effector guess must pick it). Written for mmdyn's tests. -->
<robot name="diff_two_arms">
  <link name="base_link"><inertial><origin xyz="0.01 -0.02 0.15"/><mass value="10.0"/><inertia ixx="0.3" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0.5"/></inertial></link>
  <link name="left_wheel_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.8"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.08" length="0.04"/></geometry></collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="left_wheel_link"/>
    <origin xyz="0.000000 0.200000 0.08" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <link name="right_wheel_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.8"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.08" length="0.04"/></geometry></collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="right_wheel_link"/>
    <origin xyz="0.000000 -0.200000 0.08" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>
  <link name="left_arm_link"><inertial><origin xyz="0.08 0.01 0.02"/><mass value="0.9"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.003"/></inertial></link>
  <joint name="left_arm_joint" type="continuous"><parent link="base_link"/><child link="left_arm_link"/><origin xyz="0.1 0.12 0.35"/><axis xyz="0 0 1"/><limit effort="50" velocity="2"/></joint>
  <link name="left_tool_link"><inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>
  <joint name="left_tool_joint" type="fixed"><parent link="left_arm_link"/><child link="left_tool_link"/><origin xyz="0.2 0 0"/></joint>
  <link name="right_slide_link"><inertial><origin xyz="0 0 0.05"/><mass value="1.1"/><inertia ixx="0.006" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.004"/></inertial></link>
  <joint name="right_slide_joint" type="prismatic"><parent link="base_link"/><child link="right_slide_link"/><origin xyz="0.1 -0.12 0.3"/><axis xyz="0 0 1"/><limit lower="-0.1" upper="0.25" effort="50" velocity="2"/></joint>
  <link name="right_arm_link"><inertial><origin xyz="0.1 0 0"/><mass value="0.6"/><inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/></inertial></link>
  <joint name="right_arm_joint" type="revolute"><parent link="right_slide_link"/><child link="right_arm_link"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-1.8" upper="1.8" effort="50" velocity="2"/></joint>
  <link name="right_tool_link"><inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial></link>
  <joint name="right_tool_joint" type="fixed"><parent link="right_arm_link"/><child link="right_tool_link"/><origin xyz="0.2 0 0"/></joint>
</robot>
