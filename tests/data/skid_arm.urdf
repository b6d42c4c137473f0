<?xml version="1.0"?>
<!-- A Husky-like 4-wheel skid-steered base (wheelbase 0.512 m, track 0.5708 m, wheel radius
     0.1651 m) with a 3-joint arm, for mmdyn's tests.  The base frame base_link sits on the
     ground plane under the wheels' centroid.  Not a model of any product: round inertias.
     Load it with base="skid" (the URDF does not say the kind; four wheels could be a
     mecanum or an omni base too). -->
<robot name="skid_arm">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="33.0"/>
      <inertia ixx="0.6" ixy="0" ixz="0" iyy="1.3" iyz="0" izz="1.6"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <geometry><box size="0.99 0.67 0.25"/></geometry>
    </collision>
  </link>

  <link name="front_left_wheel_link">
    <inertial><mass value="2.637"/><inertia ixx="0.02467" ixy="0" ixz="0" iyy="0.04411" iyz="0" izz="0.02467"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1651" length="0.1143"/></geometry></collision>
  </link>
  <joint name="front_left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="front_left_wheel_link"/>
    <origin xyz="0.256 0.2854 0.1651" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>

  <link name="front_right_wheel_link">
    <inertial><mass value="2.637"/><inertia ixx="0.02467" ixy="0" ixz="0" iyy="0.04411" iyz="0" izz="0.02467"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1651" length="0.1143"/></geometry></collision>
  </link>
  <joint name="front_right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="front_right_wheel_link"/>
    <origin xyz="0.256 -0.2854 0.1651" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>

  <link name="rear_left_wheel_link">
    <inertial><mass value="2.637"/><inertia ixx="0.02467" ixy="0" ixz="0" iyy="0.04411" iyz="0" izz="0.02467"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1651" length="0.1143"/></geometry></collision>
  </link>
  <joint name="rear_left_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="rear_left_wheel_link"/>
    <origin xyz="-0.256 0.2854 0.1651" rpy="0 0 0"/><axis xyz="0 1 0"/>
  </joint>

  <link name="rear_right_wheel_link">
    <inertial><mass value="2.637"/><inertia ixx="0.02467" ixy="0" ixz="0" iyy="0.04411" iyz="0" izz="0.02467"/></inertial>
    <collision><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1651" length="0.1143"/></geometry></collision>
  </link>
  <!-- this URDF's right-side axles point -y, as many do: mmdyn must not care -->
  <joint name="rear_right_wheel_joint" type="continuous">
    <parent link="base_link"/><child link="rear_right_wheel_link"/>
    <origin xyz="-0.256 -0.2854 0.1651" rpy="0 0 0"/><axis xyz="0 -1 0"/>
  </joint>

  <link name="arm_base_link">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.004"/></inertial>
  </link>
  <joint name="arm_mount_joint" type="fixed">
    <parent link="base_link"/><child link="arm_base_link"/>
    <origin xyz="0.2 0 0.38" rpy="0 0 0"/>
  </joint>
  <link name="shoulder_link">
    <inertial><origin xyz="0 0 0.05"/><mass value="1.5"/><inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.003"/></inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="arm_base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="50" velocity="2"/>
  </joint>
  <link name="upper_arm_link">
    <inertial><origin xyz="0.2 0 0"/><mass value="2.0"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="50" velocity="2"/>
  </joint>
  <link name="forearm_link">
    <inertial><origin xyz="0.15 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="30" velocity="2"/>
  </joint>
  <link name="tool_link"/>
  <joint name="tool_joint" type="fixed">
    <parent link="forearm_link"/><child link="tool_link"/>
    <origin xyz="0.3 0 0"/>
  </joint>
</robot>
