<?xml version="1.0"?>
<!-- mmdyn test robot: what real ROS descriptions have — includes across two packages
     through $(find), xacro arguments, $(optenv) with a default, an optional accessory
     included unconditionally (a camera package the user may not have) -->
<robot name="ws_robot" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="with_arm" default="true"/>
  <xacro:arg name="with_camera" default="false"/>
  <xacro:property name="wheel_radius" value="$(optenv WS_WHEEL_RADIUS 0.08)"/>
  <xacro:include filename="$(find my_arm_pkg)/urdf/arm.xacro"/>
  <xacro:include filename="$(find fancy_camera_description)/urdf/camera.xacro"/>

  <link name="base_link">
    <inertial><origin xyz="0 0 0.1"/><mass value="10"/>
      <inertia ixx="0.1" iyy="0.15" izz="0.2" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <xacro:macro name="wheel" params="side y">
    <joint name="wheel_${side}_joint" type="continuous">
      <parent link="base_link"/><child link="wheel_${side}_link"/>
      <origin xyz="0 ${y} ${wheel_radius}" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
      <limit effort="5" velocity="20"/>
    </joint>
    <link name="wheel_${side}_link">
      <inertial><mass value="0.5"/><inertia ixx="0.001" iyy="0.001" izz="0.0016" ixy="0" ixz="0" iyz="0"/></inertial>
      <collision><geometry><cylinder radius="${wheel_radius}" length="0.03"/></geometry></collision>
    </link>
  </xacro:macro>
  <xacro:wheel side="left" y="0.2"/>
  <xacro:wheel side="right" y="-0.2"/>
  <xacro:if value="$(arg with_arm)">
    <xacro:two_link_arm parent="base_link"/>
  </xacro:if>
  <xacro:if value="$(arg with_camera)">
    <xacro:fancy_camera parent="base_link"/>
  </xacro:if>
</robot>
