<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="two_link_arm" params="parent">
    <joint name="arm_joint1" type="revolute">
      <parent link="${parent}"/><child link="arm_link1"/>
      <origin xyz="0.1 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>
      <limit lower="-3" upper="3" effort="20" velocity="2"/>
    </joint>
    <link name="arm_link1">
      <inertial><origin xyz="0.15 0 0"/><mass value="1.0"/>
        <inertia ixx="0.001" iyy="0.008" izz="0.008" ixy="0" ixz="0" iyz="0"/></inertial>
      <visual><geometry><mesh filename="package://my_arm_pkg/meshes/link.stl"/></geometry></visual>
    </link>
    <joint name="arm_joint2" type="revolute">
      <parent link="arm_link1"/><child link="arm_link2"/>
      <origin xyz="0.3 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
      <limit lower="-3" upper="3" effort="10" velocity="2"/>
    </joint>
    <link name="arm_link2">
      <inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
        <inertia ixx="0.0005" iyy="0.002" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>
    </link>
  </xacro:macro>
</robot>
