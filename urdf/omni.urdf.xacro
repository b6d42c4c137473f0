<?xml version="1.0"?>
<!--
  "omni": a 3-DOF parallelogram arm on a three-omniwheel holonomic base
  (Villarreal-Cervantes et al.).
  Render with:  xacro omni.urdf.xacro [params:=my_params.yaml] > omni.urdf

  Frames (right-handed, SI units):
    base_link    on the ground under the base CoM; x forward, y left, z up.  mmdyn
                 attaches it to the world with a Pinocchio planar joint.
    chassis      the mobile frame O_m, fixed at wheel-axle height r̄ above base_link.
    wheelI_link  wheel i at L̄·(d_iy, -d_ix, 0), d_i = column i of Ā (20); the axle points
                 along ẑ × d_i, so positive spin rolls the base along d_i and the wheel
                 rates are θ̇ = R̄⁻¹ Āᵀ η_m (21), η_m = body-frame base twist.
    arm_base     O_0 = [l_mx, 0, l_mz] in O_m, rotated R_x(π/2): the arm moves in the
                 vertical x-z plane; its z axis (all arm joint axes) is -y of the mobile.
    The arm is a kinematic tree; the parallelogram closes through a linear coupling:
      q1_joint     arm_base -> link1, angle q1            (actuated, τ_1)
      q2_joint     arm_base -> link2, angle q2            (actuated, τ_2)
      link3_joint  link2 [l2,0,0] -> link3, angle q1 - q2 (passive; link3 stays parallel to link1)
      link4_joint  link1 [l1,0,0] -> link4 (origin yaw π), angle q2 - q1
                   (passive; link4 orientation R_z(q2 + π))
      q3_joint     link4 [l4,0,0] -> link5, angle q3      (actuated, τ_3)
    The loop closes where link3's tip [l3,0,0] meets link4 at [-l2,0,0] (needs l3 = l1).
-->
<robot name="omni" xmlns:xacro="http://www.ros.org/wiki/xacro"
       xmlns:mmdyn="urn:mmdyn:urdf">

  <xacro:arg name="params" default="omni.yaml"/>
  <xacro:include filename="common.xacro"/>
  <xacro:property name="P" value="${xacro.load_yaml('$(arg params)')}"/>
  <xacro:property name="C" value="${P['chassis']}"/>
  <xacro:property name="W" value="${P['wheels']}"/>
  <xacro:property name="A" value="${P['arm']}"/>
  <xacro:property name="r" value="${W['radius']}"/>
  <xacro:property name="Lb" value="${W['lever']}"/>
  <xacro:property name="J" value="${W['spin_inertia']}"/>
  <xacro:property name="d" value="${W['directions']}"/>

  <!-- mmdyn extensions (ignored by other URDF readers). -->
  <mmdyn:base type="omni" wheels="wheel1_joint wheel2_joint wheel3_joint"/>
  <mmdyn:coupling joint="link3_joint">
    <mmdyn:term joint="q1_joint" gain="1"/>
    <mmdyn:term joint="q2_joint" gain="-1"/>
  </mmdyn:coupling>
  <mmdyn:coupling joint="link4_joint">
    <mmdyn:term joint="q2_joint" gain="1"/>
    <mmdyn:term joint="q1_joint" gain="-1"/>
  </mmdyn:coupling>
  <mmdyn:closure frame_a="link3_tip" frame_b="link4_closure"/>

  <link name="base_link"/>

  <joint name="chassis_joint" type="fixed">
    <parent link="base_link"/>
    <child link="chassis"/>
    <origin xyz="0 0 ${r}" rpy="0 0 0"/>
  </joint>
  <link name="chassis">
    <!-- The wheels' transverse inertia (3 × J̄/2) is taken out of the yaw inertia: the
         base's total stays I_0zz, as in the paper. -->
    <xacro:mm_inertial mass="${C['mass']}" xyz="0 0 0"
        I="${dict(ixx=C['ixx'], iyy=C['iyy'], izz=C['izz'] - 3*J/2, ixy=0, ixz=0, iyz=0)}"/>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="${C['visual_radius']}" length="${C['visual_height']}"/></geometry>
      <material name="mm_base"><color rgba="0.85 0.85 0.88 1"/></material>
    </visual>
  </link>

  <xacro:macro name="omni_wheel" params="i">
    <xacro:mm_wheel name="wheel${i}" parent="chassis"
        xyz="${Lb*d[i-1][1]} ${-Lb*d[i-1][0]} 0" yaw="${atan2(d[i-1][1], d[i-1][0])}"
        radius="${r}" width="${W['visual_width']}" spin_inertia="${J}" effort="${W['effort_limit']}"/>
  </xacro:macro>
  <xacro:omni_wheel i="1"/>
  <xacro:omni_wheel i="2"/>
  <xacro:omni_wheel i="3"/>

  <xacro:mm_frame name="arm_base" parent="chassis" xyz="${A['l_mx']} 0 ${A['l_mz']}" rpy="${pi/2} 0 0"/>

  <xacro:macro name="arm_link" params="name parent joint xyz yaw">
    <joint name="${joint}" type="revolute">
      <parent link="${parent}"/>
      <child link="${name}"/>
      <origin xyz="${xyz}" rpy="0 0 ${yaw}"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-4*pi}" upper="${4*pi}" effort="${A['effort_limit']}" velocity="10.0"/>
    </joint>
  </xacro:macro>

  <xacro:arm_link name="link1" parent="arm_base" joint="q1_joint" xyz="0 0 0" yaw="0"/>
  <link name="link1">
    <xacro:mm_inertial mass="${A['link1']['mass']}" xyz="${A['link1']['com_x']} 0 ${A['link1']['com_z']}" I="${A['link1']}"/>
    <xacro:mm_bar_visual name="link1" start="0" stop="${A['l1']}" thickness="${A['visual_thickness']}" rgba="0.9 0.45 0.1 1"/>
  </link>
  <xacro:arm_link name="link2" parent="arm_base" joint="q2_joint" xyz="0 0 0" yaw="0"/>
  <link name="link2">
    <xacro:mm_inertial mass="${A['link2']['mass']}" xyz="${A['link2']['com_x']} 0 ${A['link2']['com_z']}" I="${A['link2']}"/>
    <xacro:mm_bar_visual name="link2" start="0" stop="${A['l2']}" thickness="${A['visual_thickness']}" rgba="0.1 0.45 0.9 1"/>
  </link>
  <xacro:arm_link name="link3" parent="link2" joint="link3_joint" xyz="${A['l2']} 0 0" yaw="0"/>
  <link name="link3">
    <xacro:mm_inertial mass="${A['link3']['mass']}" xyz="${A['link3']['com_x']} 0 ${A['link3']['com_z']}" I="${A['link3']}"/>
    <xacro:mm_bar_visual name="link3" start="0" stop="${A['l3']}" thickness="${A['visual_thickness']*0.8}" rgba="0.3 0.7 0.3 1"/>
  </link>
  <xacro:arm_link name="link4" parent="link1" joint="link4_joint" xyz="${A['l1']} 0 0" yaw="${pi}"/>
  <link name="link4">
    <xacro:mm_inertial mass="${A['link4']['mass']}" xyz="${A['link4']['com_x']} 0 ${A['link4']['com_z']}" I="${A['link4']}"/>
    <xacro:mm_bar_visual name="link4" start="${-A['l2']}" stop="${A['l4']}" thickness="${A['visual_thickness']}" rgba="0.6 0.2 0.7 1"/>
  </link>
  <xacro:arm_link name="link5" parent="link4" joint="q3_joint" xyz="${A['l4']} 0 0" yaw="0"/>
  <link name="link5">
    <xacro:mm_inertial mass="${A['link5']['mass']}" xyz="${A['link5']['com_x']} 0 ${A['link5']['com_z']}" I="${A['link5']}"/>
    <xacro:mm_bar_visual name="link5" start="0" stop="${A['l5']}" thickness="${A['visual_thickness']*0.8}" rgba="0.9 0.8 0.1 1"/>
  </link>

  <xacro:mm_frame name="end_effector" parent="link5" xyz="${A['l5']} 0 0"/>
  <xacro:mm_frame name="link3_tip" parent="link3" xyz="${A['l3']} 0 0"/>
  <xacro:mm_frame name="link4_closure" parent="link4" xyz="${-A['l2']} 0 0"/>

  <!-- Actuators, in the order of eq. (26): wheels τ̄ = [τ_4, τ_5, τ_6], then arm τ = [τ_1, τ_2, τ_3]. -->
  <xacro:mm_actuator joint="wheel1_joint"/>
  <xacro:mm_actuator joint="wheel2_joint"/>
  <xacro:mm_actuator joint="wheel3_joint"/>
  <xacro:mm_actuator joint="q1_joint"/>
  <xacro:mm_actuator joint="q2_joint"/>
  <xacro:mm_actuator joint="q3_joint"/>

</robot>
