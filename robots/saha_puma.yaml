# Source: S. K. Saha, "Recursive Robot Dynamics"
# (Introduction to Robotics, ch. 9), Example 9.5 "Inverse Dynamics of PUMA Architecture" (Fig. 9.10),
# Table 9.3 (a) DH parameters, (b) mass and inertia parameters. No closed-form results in the book (plots only).
# Units: SI (m, kg, kg m^2, m/s^2, rad).
# Saha's DH (b_i, theta_i, a_i, alpha_i) is standard (distal) DH with b_i = d; his link-i frame (frame i+1) is
# frame i here. All theta_i are JV with initial value [0] -> constant offset 0. Frames 5 and 6 are assigned
# differently from the book's Fig. 6.6 / Table 6.2 (stated in the text), hence alpha_4 = alpha_5 = -pi/2.
# COM: Saha's r_i = vector from C_i to O_{i+1} in the link frame, so com = -r_i.
#   Link 3: r_3 = [0.02, 0, -0.197] -> com = [-0.02, 0, 0.197]: 0.197 m along the forearm direction (z3, towards
#   the wrist, d4 = 0.432), on the line through joint 3's axis (i.e. a3 = 0.02 m off the forearm axis z3).
# Inertia: Table 9.3(b) I_xx, I_yy, I_zz (all products 0), about C_i in the link frame. All rows are PSD and
# satisfy the triangle inequality (link 6: 0.0141 <= 0.0071 + 0.0071, margin 1e-4).
# Gravity: not stated in the example; base Z taken vertical up -> [0, 0, -9.81] (consistent with Ex. 9.9:
# in free fall from theta = 0 joint 2 turns positive "due to a3 = 0.02").
name: saha_puma
convention: standard
gravity: [0, 0, -9.81]
links:
  - name: link1
    joint: revolute
    d: 0
    theta: 0
    a: 0
    alpha: "-pi/2"
    mass: 10.521
    com: [0, 0, -0.054]            # r = [0, 0, 0.054]
    inertia: {ixx: 1.612, iyy: 1.612, izz: 0.5091, ixy: 0, ixz: 0, iyz: 0}
  - name: link2
    joint: revolute
    d: 0.149
    theta: 0
    a: 0.432
    alpha: 0
    mass: 15.761
    com: [-0.292, 0, 0]            # r = [0.292, 0, 0]
    inertia: {ixx: 0.4898, iyy: 8.0783, izz: 8.2672, ixy: 0, ixz: 0, iyz: 0}
  - name: link3
    joint: revolute
    d: 0
    theta: 0
    a: 0.02
    alpha: "-pi/2"
    mass: 8.767
    com: [-0.02, 0, 0.197]         # r = [0.02, 0, -0.197]
    inertia: {ixx: 3.3768, iyy: 3.3768, izz: 0.3009, ixy: 0, ixz: 0, iyz: 0}
  - name: link4
    joint: revolute
    d: 0.432
    theta: 0
    a: 0
    alpha: "-pi/2"
    mass: 1.052
    com: [0, 0.057, 0]             # r = [0, -0.057, 0]
    inertia: {ixx: 0.181, iyy: 0.1273, izz: 0.181, ixy: 0, ixz: 0, iyz: 0}
  - name: link5
    joint: revolute
    d: 0
    theta: 0
    a: 0
    alpha: "-pi/2"
    mass: 1.052
    com: [0, 0, 0.007]             # r = [0, 0, -0.007]
    inertia: {ixx: 0.0735, iyy: 0.1273, izz: 0.0735, ixy: 0, ixz: 0, iyz: 0}
  - name: link6
    joint: revolute
    d: 0.05
    theta: 0
    a: 0
    alpha: 0
    mass: 0.351
    com: [0, 0, -0.019]            # r = [0, 0, 0.019]
    inertia: {ixx: 0.0071, iyy: 0.0071, izz: 0.0141, ixy: 0, ixz: 0, iyz: 0}
