<?xml version="1.0"?>
<!-- mmdyn test package (tests/test_real_robots.py): a differential base with a two-joint arm
     whose wrist roll has little inertia behind a large Gazebo-style damping (as Fetch's:
     d = 5 N·m·s/rad on about 1e-3 kg·m²): the passive decay is ~5000 /s, too fast for RK4 at 1 ms -->
<robot name="stiff_wrist">
  <link name="base_link">
    <inertial><mass value="20.0"/><inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.5"/></inertial>
  </link>
  <link name="wheel_left_link">
    <inertial><mass value="0.5"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.08" length="0.04"/></geometry></collision>
  </link>
  <link name="wheel_right_link">
    <inertial><mass value="0.5"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.08" length="0.04"/></geometry></collision>
  </link>
  <link name="upper_arm_link">
    <inertial><origin xyz="0.15 0 0"/><mass value="2.0"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="wrist_link">
    <inertial><mass value="0.3"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/><child link="wheel_left_link"/>
    <origin xyz="0 0.2 0.08" rpy="0 0 0"/><axis xyz="0 1 0"/><limit effort="20" velocity="10"/>
  </joint>
  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/><child link="wheel_right_link"/>
    <origin xyz="0 -0.2 0.08" rpy="0 0 0"/><axis xyz="0 1 0"/><limit effort="20" velocity="10"/>
  </joint>
  <joint name="shoulder_joint" type="revolute">
    <parent link="base_link"/><child link="upper_arm_link"/>
    <origin xyz="0.1 0 0.4" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="50" velocity="2"/>
    <dynamics damping="1.0"/>
  </joint>
  <joint name="wrist_roll_joint" type="continuous">
    <parent link="upper_arm_link"/><child link="wrist_link"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit effort="10" velocity="3"/>
    <dynamics damping="5.0"/>
  </joint>
</robot>
