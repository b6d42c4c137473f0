<?xml version="1.0"?>
<!-- Macros shared by the mmdyn robot descriptions.  SI units throughout. -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <!-- Inertial block from a parameter mapping with keys ixx, iyy, izz, ixy, ixz, iyz
       (inertia about the CoM, in the link frame). -->
  <xacro:macro name="mm_inertial" params="mass xyz I">
    <inertial>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <mass value="${mass}"/>
      <inertia ixx="${I['ixx']}" iyy="${I['iyy']}" izz="${I['izz']}"
               ixy="${I['ixy']}" ixz="${I['ixz']}" iyz="${I['iyz']}"/>
    </inertial>
  </xacro:macro>

  <!-- A drive wheel on a continuous joint.  The joint frame's z axis is the spin axis:
       it is the parent's z axis turned by roll -π/2 (so it lies horizontal) and then by
       `yaw` about the vertical, so the axle points along (-sin yaw, cos yaw, 0).  Rolling
       without slip, a positive spin moves the wheel centre (and the base) along
       (cos yaw, sin yaw, 0) in the parent frame.  The wheel is massless (its mass is part of
       the base in both papers) and carries its spin inertia J about the axle and J/2
       about the two transverse axes (thin disk: the least that is physically valid). -->
  <xacro:macro name="mm_wheel" params="name parent xyz yaw radius width spin_inertia effort">
    <joint name="${name}_joint" type="continuous">
      <parent link="${parent}"/>
      <child link="${name}_link"/>
      <origin xyz="${xyz}" rpy="${-pi/2} 0 ${yaw}"/>
      <axis xyz="0 0 1"/>
      <limit effort="${effort}" velocity="100.0"/>
    </joint>
    <link name="${name}_link">
      <inertial>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <mass value="0.0"/>
        <inertia ixx="${spin_inertia/2}" iyy="${spin_inertia/2}" izz="${spin_inertia}"
                 ixy="0" ixz="0" iyz="0"/>
      </inertial>
      <visual>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry><cylinder radius="${radius}" length="${width}"/></geometry>
        <material name="mm_dark"><color rgba="0.15 0.15 0.15 1"/></material>
      </visual>
      <collision>
        <origin xyz="0 0 0" rpy="0 0 0"/>
        <geometry><cylinder radius="${radius}" length="${width}"/></geometry>
      </collision>
    </link>
  </xacro:macro>

  <!-- A box visual along the link's x axis, from x = start to x = stop (stop > start). -->
  <xacro:macro name="mm_bar_visual" params="name start stop thickness rgba">
    <visual>
      <origin xyz="${(start + stop)/2} 0 0" rpy="0 0 0"/>
      <geometry><box size="${stop - start} ${thickness} ${thickness}"/></geometry>
      <material name="mm_bar_${name}"><color rgba="${rgba}"/></material>
    </visual>
  </xacro:macro>

  <!-- A standard ROS transmission: marks `joint` as actuated (mmdyn reads these). -->
  <xacro:macro name="mm_actuator" params="joint">
    <transmission name="${joint}_transmission">
      <type>transmission_interface/SimpleTransmission</type>
      <joint name="${joint}">
        <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      </joint>
      <actuator name="${joint}_motor">
        <mechanicalReduction>1</mechanicalReduction>
      </actuator>
    </transmission>
  </xacro:macro>

  <!-- A frame fixed to `parent` (a massless link), for points of interest. -->
  <xacro:macro name="mm_frame" params="name parent xyz rpy:='0 0 0'">
    <joint name="${name}_joint" type="fixed">
      <parent link="${parent}"/>
      <child link="${name}"/>
      <origin xyz="${xyz}" rpy="${rpy}"/>
    </joint>
    <link name="${name}"/>
  </xacro:macro>

</robot>
