# Parameters of the "diff" mobile manipulator.
#
# Source: J. G. Pérez-Fuentevilla, A. B. Morales-Díaz, A. Rodríguez-Ángeles,
# "Control de un robot manipulador móvil de dos grados de libertad" (CINVESTAV),
# ../shared/papers/001_6ae913502c7da143.txt.  Every value below is Table 1 of that
# paper unless its comment says otherwise.  Units: SI (kg, m, kg·m²).
#
# Read by urdf/diff.urdf.xacro (xacro.load_yaml) and by mmdyn.description, which
# checks every inertia for physical validity before Pinocchio sees it.
#
# Body numbering follows the paper: body 1 is the mobile base (chassis), bodies 2 and
# 3 are the first and second arm links (the paper's m_1, m_2, m_3 and I_1, I_2, I_3).

robot: diff
paper: "Pérez-Fuentevilla et al., Control de un robot manipulador móvil de dos grados de libertad"

chassis:
  mass: 8.971            # m_1 [kg], Table 1 ("Móvil").  Includes the wheels.
  # Inertia about the chassis CoM, in the chassis frame (x forward, y left, z up).
  # I_1 = diag(I_1xx, I_1yy, I_1zz): the paper takes the bodies as symmetric (Sec. 2).
  ixx: 0.038             # I_1xx
  iyy: 0.065             # I_1yy
  izz: 0.098             # I_1zz (total yaw inertia of the base, wheels included)
  ixy: 0.0
  ixz: 0.0
  iyz: 0.0
  # "p_x, p_y, p_z: distancias al centro de masas c_1 del móvil".  The appendix
  # (d_13, d_23 of A.1) places the CoM at body-frame (x, y) = (p_y, -p_x); see
  # urdf/README.md.  p_z is measured up from the chassis centre (axle height).
  p_x: 0.0               # p_x [m]
  p_y: 0.0               # p_y [m]
  p_z: 0.000785          # p_z [m]
  height: 0.050          # h [m]: chassis box height, centred at axle height R
  # Visual-only box footprint (not in the paper): length and width of the chassis box.
  visual_length: 0.30
  visual_width: 0.18

wheels:
  radius: 0.040          # R [m]
  half_track: 0.1125     # L [m]: lateral distance from the longitudinal axis to a wheel
  # Spin inertia of each drive wheel about its axle [kg·m²].  The paper models no wheel
  # inertia, so the default 0 reproduces its model exactly.  A value J > 0 enters the
  # reduced inertia as Sᵀ diag(J) S (see mmdyn.reduction).  The wheel's transverse
  # inertia (J/2, thin disk) is subtracted from the chassis yaw inertia so that the
  # base's total yaw inertia stays I_1zz.
  spin_inertia: 0.0
  visual_width: 0.02     # visual only

arm:
  # "L_x, L_y: distancia desde el eje longitudinal y transversal del móvil hasta el
  # anclaje con el primer eslabón": from eq. (1) the shoulder sits at body-frame
  # (x, y) = (L_y, L_x), at height R + h/2 above the ground.
  L_x: 0.0               # L_x [m]
  L_y: 0.08              # L_y [m]
  link1:                 # "Eslabón 1": the paper's body 2
    mass: 1.308          # m_2 [kg]
    length: 0.4          # L_1 [m]
    com: 0.2             # L_c1 [m], along the link
    # Inertia about the link CoM in the link frame: x along the link, z along the joint
    # axis (the appendix's d_44 contains I_2zz; d_33 contains I_2xx sin²φ1 + I_2yy cos²φ1).
    ixx: 0.0003358       # I_2xx
    iyy: 0.016           # I_2yy
    izz: 0.017           # I_2zz
    ixy: 0.0
    ixz: 0.0
    iyz: 0.0
    effort_limit: 50.0   # [N·m] not in the paper; chosen for the saturation study
  link2:                 # "Eslabón 2": the paper's body 3
    mass: 1.045          # m_3 [kg]
    length: 0.3          # L_2 [m]
    com: 0.156532        # L_c2 [m]
    ixx: 0.0006392       # I_3xx
    iyy: 0.007           # I_3yy
    izz: 0.008           # I_3zz
    ixy: 0.0
    ixz: 0.0
    iyz: 0.0
    effort_limit: 50.0   # [N·m] not in the paper; chosen for the saturation study
  visual_thickness: 0.03 # visual only

actuators:
  wheel_effort_limit: 20.0  # [N·m] per wheel; not in the paper; chosen for the saturation study

gravity: 9.81            # g [m/s²]; the paper does not print it (the omni paper uses 9.81)

# Table 1's arm-link inertias violate the triangle inequality (I_xx + I_yy >= I_zz):
#   link1: 0.0003358 + 0.016 = 0.0163358 < 0.017
#   link2: 0.0006392 + 0.007 = 0.0076392 < 0.008
# No rigid body has such an inertia.  They are kept as printed, so that mmdyn reproduces
# the paper's model; mmdyn only accepts them because they are listed here, with the
# reason.  (Pinocchio does not need the inequality: M stays positive definite.)
waive_physicality:
  link1: "Table 1 prints I_2 = diag(0.0003358, 0.016, 0.017): kept to reproduce the paper"
  link2: "Table 1 prints I_3 = diag(0.0006392, 0.007, 0.008): kept to reproduce the paper"
