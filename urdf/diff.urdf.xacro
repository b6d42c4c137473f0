<?xml version="1.0"?>
<!--
  "diff": a 2-link arm on a (2,0) differential-drive base (Pérez-Fuentevilla et al.).
  Render with:  xacro diff.urdf.xacro [params:=my_params.yaml] > diff.urdf

  Frames (all right-handed, SI units):
    base_link   on the ground, under the axle midpoint; x forward, y left, z up.
                mmdyn attaches it to the world with a Pinocchio planar joint
                (q = [x, y, cos θ, sin θ], body-frame velocities [v_x, v_y, ω]).
    chassis     fixed at axle height R above base_link.
    wheel_*     continuous joints on the axle, y = -L (right) and +L (left); axle along +y,
                so positive spin drives the robot forward (the paper's τ_d, τ_i).
    link1       shoulder at (L_y, L_x, h/2) in the chassis frame, i.e. at height R + h/2
                (eq. 1); joint frame = R_x(π/2): link x along the link, link z (joint axis)
                along -y of the base, so φ1 > 0 lifts the arm.
    link2       elbow at (L_1, 0, 0) in link1.
    end_effector  at (L_2, 0, 0) in link2.
-->
<robot name="diff" xmlns:xacro="http://www.ros.org/wiki/xacro"
       xmlns:mmdyn="urn:mmdyn:urdf">

  <xacro:arg name="params" default="diff.yaml"/>
  <xacro:include filename="common.xacro"/>
  <xacro:property name="P" value="${xacro.load_yaml('$(arg params)')}"/>
  <xacro:property name="C" value="${P['chassis']}"/>
  <xacro:property name="W" value="${P['wheels']}"/>
  <xacro:property name="A" value="${P['arm']}"/>
  <xacro:property name="R" value="${W['radius']}"/>
  <xacro:property name="J" value="${W['spin_inertia']}"/>

  <!-- mmdyn extension (ignored by other URDF readers): the base type and its wheels. -->
  <mmdyn:base type="differential" wheels="wheel_right_joint wheel_left_joint"/>

  <link name="base_link"/>

  <joint name="chassis_joint" type="fixed">
    <parent link="base_link"/>
    <child link="chassis"/>
    <origin xyz="0 0 ${R}" rpy="0 0 0"/>
  </joint>
  <link name="chassis">
    <!-- CoM at body (p_y, -p_x), as the appendix (A.1) has it.  The wheels' transverse
         inertia (2 × J/2) is taken out of the yaw inertia: the base's total stays I_1zz. -->
    <xacro:mm_inertial mass="${C['mass']}" xyz="${C['p_y']} ${-C['p_x']} ${C['p_z']}"
        I="${dict(ixx=C['ixx'], iyy=C['iyy'], izz=C['izz'] - 2*J/2, ixy=C['ixy'], ixz=C['ixz'], iyz=C['iyz'])}"/>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="${C['visual_length']} ${C['visual_width']} ${C['height']}"/></geometry>
      <material name="mm_base"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
  </link>

  <xacro:mm_wheel name="wheel_right" parent="chassis" xyz="0 ${-W['half_track']} 0" yaw="0"
      radius="${R}" width="${W['visual_width']}" spin_inertia="${J}"
      effort="${P['actuators']['wheel_effort_limit']}"/>
  <xacro:mm_wheel name="wheel_left" parent="chassis" xyz="0 ${W['half_track']} 0" yaw="0"
      radius="${R}" width="${W['visual_width']}" spin_inertia="${J}"
      effort="${P['actuators']['wheel_effort_limit']}"/>

  <joint name="phi1_joint" type="revolute">
    <parent link="chassis"/>
    <child link="link1"/>
    <origin xyz="${A['L_y']} ${A['L_x']} ${C['height']/2}" rpy="${pi/2} 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="${-2*pi}" upper="${2*pi}" effort="${A['link1']['effort_limit']}" velocity="10.0"/>
  </joint>
  <link name="link1">
    <xacro:mm_inertial mass="${A['link1']['mass']}" xyz="${A['link1']['com']} 0 0" I="${A['link1']}"/>
    <xacro:mm_bar_visual name="phi1" start="0" stop="${A['link1']['length']}" thickness="${A['visual_thickness']}" rgba="0.9 0.45 0.1 1"/>
  </link>

  <joint name="phi2_joint" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="${A['link1']['length']} 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="${-2*pi}" upper="${2*pi}" effort="${A['link2']['effort_limit']}" velocity="10.0"/>
  </joint>
  <link name="link2">
    <xacro:mm_inertial mass="${A['link2']['mass']}" xyz="${A['link2']['com']} 0 0" I="${A['link2']}"/>
    <xacro:mm_bar_visual name="phi2" start="0" stop="${A['link2']['length']}" thickness="${A['visual_thickness']*0.8}" rgba="0.1 0.45 0.9 1"/>
  </link>

  <xacro:mm_frame name="end_effector" parent="link2" xyz="${A['link2']['length']} 0 0"/>

  <!-- Actuators, in the paper's order: τ_red = [τ_d, τ_i, τ_1, τ_2] (eq. 10). -->
  <xacro:mm_actuator joint="wheel_right_joint"/>
  <xacro:mm_actuator joint="wheel_left_joint"/>
  <xacro:mm_actuator joint="phi1_joint"/>
  <xacro:mm_actuator joint="phi2_joint"/>

</robot>
