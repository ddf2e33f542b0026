# Source: S. K. Saha, "Recursive Robot Dynamics"
# (Introduction to Robotics, ch. 9), Example 9.3 "Two-link Planar Arm" (Fig. 9.5), Eqs. (9.25)-(9.31b).
# Units: SI (m, kg, kg m^2, m/s^2, rad).
# Saha's DH (b_i, theta_i, a_i, alpha_i) is standard (distal) DH with b_i = d; link i lives in his frame i+1
# = frame i here (origin on joint i+1's axis, at the link tip).
# Symbolic in the book (a1, a2, m1, m2); the defaults below are our choice (links 1-2 of Table 9.2), not the
# book's. As in the example, each mass centre is at mid-length, d_i = a_i/2 (so com = -r = [-a_i/2, 0, 0]),
# and I_i is the thin-rod inertia (m_i a_i^2/12) diag(0, 1, 1) as in Eq. (9.23c)/(9.27a).
# Gravity: Example 9.3 has none (it only gives I, C, h). We use -Y, the convention of the planar arms of
# Example 9.4 / Eq. (9.42d); the gravity vector then equals Eq. (9.42d) with link 3 removed (m3 = 0).
# Book results: i11 (9.29), i21 (9.27d), i22 (9.27a); c11..c22 (9.30a-d); h1, h2 (9.31a-b).
name: saha_planar2r
convention: standard
gravity: [0, -9.81, 0]
parameters:
  a1: 0.3
  a2: 0.25
  m1: 0.5
  m2: 0.4
links:
  - name: link1
    joint: revolute
    a: a1
    alpha: 0
    d: 0
    theta: 0
    mass: m1
    com: ["-a1/2", 0, 0]
    inertia: {ixx: 0, iyy: "m1*a1**2/12", izz: "m1*a1**2/12", ixy: 0, ixz: 0, iyz: 0}
  - name: link2
    joint: revolute
    a: a2
    alpha: 0
    d: 0
    theta: 0
    mass: m2
    com: ["-a2/2", 0, 0]
    inertia: {ixx: 0, iyy: "m2*a2**2/12", izz: "m2*a2**2/12", ixy: 0, ixz: 0, iyz: 0}
