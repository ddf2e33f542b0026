# Source: S. K. Saha, "Recursive Robot Dynamics"
# (Introduction to Robotics, ch. 9), Example 9.4 (Fig. 9.6), Table 9.2 "The DH and inertia parameters of the
# three-DOF robot arm"; closed forms in Exercise 9.11, Eqs. (9.42a-d).
# Units: SI (m, kg, kg m^2, m/s^2, rad).
# Saha's DH (b_i, theta_i, a_i, alpha_i) is standard (distal) DH with b_i = d; his link-i frame (frame i+1) is
# frame i here. Table 9.2(a): a = 0.3, 0.25, 0.22 m; b = alpha = 0; theta = JV, initial value [0] (offset 0).
# Table 9.2(b): m = 0.5, 0.4, 0.3 kg; r_i = [0.15, 0, 0], [0.125, 0, 0], [0.11, 0, 0] m is the vector from C_i to
# O_{i+1} (Eq. 9.4b, r_1 = a_1 - d_1 of Ex. 9.3), so com = -r_i = [-a_i/2, 0, 0] (mass centre at mid-link).
# Inertias (about C_i, link frame): Ixx = 0, Iyy = Izz = 0.00375, 0.00208, 0.00121 kg m^2, all products 0.
# These are exactly m_i a_i^2/12 (0.5*0.09/12 = 0.00375, 0.4*0.0625/12 = 0.0020833.., 0.3*0.0484/12 = 0.00121);
# CHANGE: we write them as "m_i*a_i**2/12" with a_i, m_i as parameters (defaults = table values) so that
# Eq. (9.42) can be checked symbolically. Link 2 therefore has Iyy = Izz = 0.0020833.. instead of the table's
# rounded 0.00208 (difference 3.3e-6 kg m^2).
# Gravity: "the gravity is working in the negative Y direction" (Example 9.4) -> [0, -9.81, 0].
name: saha_planar3r
convention: standard
gravity: [0, -9.81, 0]
parameters:
  a1: 0.3
  a2: 0.25
  a3: 0.22
  m1: 0.5
  m2: 0.4
  m3: 0.3
links:
  - name: link1
    joint: revolute
    a: a1
    alpha: 0
    d: 0
    theta: 0
    mass: m1
    com: ["-a1/2", 0, 0]          # r_1 = [0.15, 0, 0]
    inertia: {ixx: 0, iyy: "m1*a1**2/12", izz: "m1*a1**2/12", ixy: 0, ixz: 0, iyz: 0}   # table: 0.00375
  - name: link2
    joint: revolute
    a: a2
    alpha: 0
    d: 0
    theta: 0
    mass: m2
    com: ["-a2/2", 0, 0]          # r_2 = [0.125, 0, 0]
    inertia: {ixx: 0, iyy: "m2*a2**2/12", izz: "m2*a2**2/12", ixy: 0, ixz: 0, iyz: 0}   # table: 0.00208 (rounded)
  - name: link3
    joint: revolute
    a: a3
    alpha: 0
    d: 0
    theta: 0
    mass: m3
    com: ["-a3/2", 0, 0]          # r_3 = [0.11, 0, 0]
    inertia: {ixx: 0, iyy: "m3*a3**2/12", izz: "m3*a3**2/12", ixy: 0, ixz: 0, iyz: 0}   # table: 0.00121
