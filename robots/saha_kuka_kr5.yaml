# Source: S. K. Saha, "Recursive Robot Dynamics"
# (Introduction to Robotics, ch. 9), Example 9.7 "Inverse Dynamics of KUKA KR-5 Robot" (Figs. 9.14-9.15),
# Table 9.5 (a) DH parameters, (b) mass and inertia parameters (extracted from the vendor CAD model).
# No closed forms in the book (plots only).
# Units: SI (m, kg, kg m^2, m/s^2, rad).
# Saha's DH (b_i, theta_i, a_i, alpha_i) is standard (distal) DH with b_i = d; his link-i frame (frame i+1) is
# frame i here. All theta_i JV [0] -> offset 0. b2 = b3 = 0.135 with alpha2 = pi: the two offsets cancel
# (z2 = -z1), so the arm has no net lateral offset.
# Table 9.5(b) has no "Link" column; its rows are read as links 1..6 in order.
# COM: Saha's r_i = vector from C_i to O_{i+1} in the link frame, so com = -r_i.
# FLAG link 6: r_6 = [0, 0, -0.111] -> com = [0, 0, +0.111], i.e. 0.111 m beyond the flange (frame-6 origin,
#   b6 = 0.115 m past the wrist). Implausible but negligible (m6 = 0.016 kg); transcribed as given.
# CHANGED link 6 inertia: the table prints I_6 = 0 (all entries; the table rounds to 3 decimals). With the COM on
#   the joint-6 axis a zero I_6 makes the mass matrix singular (M[6,6] = 0 identically), which contradicts the
#   free-fall forward-dynamics simulation of Ex. 9.11. We use a uniform disc of m6 = 0.016 kg, radius 0.03 m
#   about z6: ixx = iyy = m r^2/4 = 3.6e-6, izz = m r^2/2 = 7.2e-6 kg m^2 (all round to 0 in the table).
# Inertia: I_xx..I_zz read as the ELEMENTS of the inertia tensor about C_i in the link frame (i.e. ixy = I_xy
#   as printed, not the negated product of inertia). Either sign reading gives a PSD tensor satisfying the
#   triangle inequality for every row (checked numerically).
# Gravity: not stated; base Z vertical up -> [0, 0, -9.81].
name: saha_kuka_kr5
convention: standard
gravity: [0, 0, -9.81]
links:
  - name: link1
    joint: revolute
    d: 0.4
    theta: 0
    a: 0.180
    alpha: "pi/2"
    mass: 26.98
    com: [-0.091, -0.067, -0.006]  # r = [0.091, 0.067, 0.006]
    inertia: {ixx: 0.322, iyy: 0.467, izz: 0.478, ixy: -0.018, ixz: -0.145, iyz: -0.014}
  - name: link2
    joint: revolute
    d: 0.135
    theta: 0
    a: 0.600
    alpha: "pi"
    mass: 15.92
    com: [-0.333, -0.002, -0.039]  # r = [0.333, 0.002, 0.039]
    inertia: {ixx: 0.541, iyy: 0.552, izz: 0.044, ixy: 0.000435, ixz: -0.005, iyz: 0.017}
  - name: link3
    joint: revolute
    d: 0.135
    theta: 0
    a: 0.120
    alpha: "-pi/2"
    mass: 25.852
    com: [-0.032, 0.008, 0.034]    # r = [0.032, -0.008, -0.034]
    inertia: {ixx: 0.775, iyy: 0.75, izz: 0.208, ixy: -0.009, ixz: 0.025, iyz: 0.007}
  - name: link4
    joint: revolute
    d: 0.620
    theta: 0
    a: 0
    alpha: "pi/2"
    mass: 4.008
    com: [0, -0.109, 0.008]        # r = [0, 0.109, -0.008]
    inertia: {ixx: 0.01, iyy: 0.02, izz: 0.024, ixy: 0.002, ixz: 0, iyz: 0}
  - name: link5
    joint: revolute
    d: 0
    theta: 0
    a: 0
    alpha: "-pi/2"
    mass: 1.615
    com: [0, 0.01, 0.033]          # r = [0, -0.01, -0.033]
    inertia: {ixx: 0.002, iyy: 0.004, izz: 0.004, ixy: 0, ixz: 0, iyz: 0}
  - name: link6
    joint: revolute
    d: 0.115
    theta: 0
    a: 0
    alpha: 0
    mass: 0.016
    com: [0, 0, 0.111]             # r = [0, 0, -0.111]  FLAG: beyond the flange (see header)
    # CHANGED (see header): table prints all zeros; uniform disc m6 = 0.016 kg, radius 0.03 m about z6.
    inertia: {ixx: 0.0000036, iyy: 0.0000036, izz: 0.0000072, ixy: 0, ixz: 0, iyz: 0}
