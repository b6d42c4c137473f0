# Parameters of the "omni" mobile manipulator.
#
# Source: M. G. Villarreal-Cervantes, C. A. Cruz-Villar, S. Saldívar, L. García,
# "Modelo dinámico acoplado y control de un manipulador paralelo móvil omnidireccional"
# (IPN), ../shared/papers/000_bd0363317d59fa49.txt.  Values are Table I unless the
# comment says otherwise.  Units: SI (kg, m, kg·m²).
#
# Table I lost most inertia subscripts in the OCR.  The reconstruction is documented
# link by link below and in urdf/README.md ("omni: Table I").  In short: links 2 and 5
# are printed as (xx, yy, zz, xy, xz, yz); links 1 and 4 lost their zz entry (their
# printed third value, ~1e-13 or ~1e-7, cannot be a moment about the joint axis: with
# it the triangle inequality fails), so zz := yy (slender link along x); link 3's
# printed order is not positive definite, and the only valid assignments make 1.53e-4
# a product of inertia.
#
# Read by urdf/omni.urdf.xacro (xacro.load_yaml) and by mmdyn.description.

robot: omni
paper: "Villarreal-Cervantes et al., Modelo dinámico acoplado y control de un manipulador paralelo móvil omnidireccional"

chassis:
  mass: 11.8316          # m_0 [kg].  Includes the wheels (the paper gives them no mass).
  izz: 0.0127            # I_0zz [kg·m²]: total yaw inertia of the base, wheels included
  # I_0xx, I_0yy are not in the paper and never enter planar motion; chosen = I_0zz so
  # the chassis inertia is physically valid.
  ixx: 0.0127
  iyy: 0.0127
  # The mobile frame O_m sits at the base CoM (s_1 = s_2 = 0 in the paper), at the wheel
  # axle height (the paper does not say; height never enters the dynamics).
  visual_radius: 0.33    # visual only
  visual_height: 0.06    # visual only

wheels:
  radius: 0.0625         # r̄ [m]
  lever: 0.28698         # L̄ [m]: distance from Z_Om to each wheel axis (Fig. 2), the
                         # bottom row of Ā (20)
  # Columns of Ā (20): direction of each wheel's traction force in the mobile frame.
  # Wheel i sits at L̄·(d_iy, -d_ix) so that its force moment about Z_Om is +L̄, and spins
  # about ẑ × d_i, so positive spin drives the base along d_i (θ̇ = R̄⁻¹ Āᵀ η_m, eq. 21).
  directions:
    - [-0.5,  0.8660254037844386]   # wheel 1: (-1/2,  √3/2)
    - [-0.5, -0.8660254037844386]   # wheel 2: (-1/2, -√3/2)
    - [ 1.0,  0.0]                  # wheel 3: ( 1,    0  )
  # J̄ [kg·m²]: spin inertia of each wheel about its axle.  Not given in the paper.
  # Chosen as a uniform disk of 0.4 kg with radius r̄ (a typical 125 mm omni wheel):
  # J̄ = ½·0.4·0.0625² = 7.8125e-4.  The wheel's transverse inertia (J̄/2, thin disk) is
  # subtracted from the chassis yaw inertia so the base's total stays I_0zz.
  spin_inertia: 7.8125e-4
  visual_width: 0.03     # visual only
  effort_limit: 3.0      # [N·m] the paper tunes the gains so |u| <= 3 N·m (Sec. IV, Fig. 4)

arm:
  # Arm base frame O_0 at [l_mx, 0, l_mz] in the mobile frame, rotated R_x(π/2), so the
  # arm moves in the vertical x-z plane of the mobile.
  l_mx: 0.1002           # l_mx [m]
  # The text uses l_mz (the height of O_0) and never l_my; Table I prints l_my = 0.0583.
  # In the arm frame O_0 the vertical axis is y_0, so l_my is read as that height:
  # l_mz := 0.0583.  It enters no entry of M, C or G (only end-effector positions).
  l_mz: 0.0583
  l1: 0.2                # l_1 [m]
  l2: 0.05               # l_2 [m]
  l3: 0.2                # l_3 [m]: must equal l_1 for the parallelogram to close
  l4: 0.25               # l_4 [m]
  l5: 0.072              # l_5 [m]: link 5 to the end effector
  # Each link: CoM at [p_cix, 0, p_ciz] in its own frame (z = joint axis, x along the
  # link); inertia about the CoM in that frame.  The printed entries are listed in the
  # order they appear in the OCR'd table, then mapped.
  link1:
    mass: 0.2404         # m_1
    com_x: 0.0687        # p_c1x
    com_z: 0.0130        # p_c1z
    # printed: 2.52E-4, 0.0017 ("I_1xx"), 8.5E-13 ("I_1zz"), 2.15E-4 ("I_1xy"),
    # 8E-13 ("I_1xz"); one entry lost.  Read with the labels as printed the tensor has
    # zz = 8.5e-13 and fails the triangle inequality (2.52e-4 + 8.5e-13 < 0.0017), so
    # the labels are shifted: (xx, yy, [zz lost], xy, xz, yz), the same pattern of
    # products (xy ~ 0, xz large, yz ~ 0) as links 2 and 5.  zz := yy.
    ixx: 2.52e-4
    iyy: 0.0017
    izz: 0.0017          # not printed; chosen = I_1yy (valid range [1.448e-3, 1.896e-3])
    ixy: 8.5e-13
    ixz: 2.15e-4
    iyz: 8.0e-13
  link2:
    mass: 0.1769         # m_2
    com_x: 0.0163        # p_c2x
    com_z: 0.0031        # p_c2z
    # printed: 9.43E-5, 1.82E-4, 1.03E-4, -7E-13, 8.91E-6, -1.94E-12 -> (xx, yy, zz, xy, xz, yz)
    ixx: 9.43e-5
    iyy: 1.82e-4
    izz: 1.03e-4
    ixy: -7.0e-13
    ixz: 8.91e-6
    iyz: -1.94e-12
  link3:
    mass: 0.1647         # m_3
    com_x: 0.1           # p_c3x
    com_z: 0.0           # p_c3z
    # printed: 1.53E-4, 0.0013, 5.82E-4 (column 1) and 0.0012, 0, 0 (column 2).  In that
    # order (xx, yy, zz, xy, xz, yz) the tensor is not positive definite
    # (xy² = 1.44e-6 > xx·yy = 1.99e-7).  Every valid assignment of the six values makes
    # 1.53e-4 a product; of those closest to the printed order, the one whose smallest
    # moment is about the link's long axis x is taken: xx = 5.82e-4, yy = 0.0013,
    # zz = 0.0012, xy = 1.53e-4 (principal moments 5.51e-4, 1.2e-3, 1.33e-3).
    ixx: 5.82e-4
    iyy: 0.0013
    izz: 0.0012
    ixy: 1.53e-4
    ixz: 0.0
    iyz: 0.0
  link4:
    mass: 0.6104         # m_4
    com_x: -0.041        # p_c4x
    com_z: 0.0163        # p_c4z
    # printed: 5.85E-4, 0.0096, 1.97E-7, -7.89E-4, 5.71E-9; one entry lost.  As for link 1,
    # (xx, yy, [zz lost], xy, xz, yz); zz := yy (valid range [9.016e-3, 1.005e-2]).
    ixx: 5.85e-4
    iyy: 0.0096
    izz: 0.0096          # not printed; chosen = I_4yy
    ixy: 1.97e-7
    ixz: -7.89e-4
    iyz: 5.71e-9
  link5:
    mass: 0.1350         # m_5
    com_x: 0.0185        # p_c5x
    com_z: 0.0002        # p_c5z
    # printed: 1.88E-5, 1.13E-4, 1.05E-4, 2.19E-8, -6E-7, 3.33E-9 -> (xx, yy, zz, xy, xz, yz)
    ixx: 1.88e-5
    iyy: 1.13e-4
    izz: 1.05e-4
    ixy: 2.19e-8
    ixz: -6.0e-7
    iyz: 3.33e-9
  effort_limit: 3.0      # [N·m] per arm motor; the paper's 3 N·m design limit
  visual_thickness: 0.02 # visual only

gravity: 9.81            # g [m/s²], Table I

waive_physicality: {}
