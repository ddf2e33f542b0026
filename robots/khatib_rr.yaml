# Khatib, "Dynamics" (Springer Handbook of Robotics, ch. "Dynamics"), section 5.3.5
# "Example: 2-DOF RR Equations of Motion" (Figure 5.10; mass matrix eq. 5.51, Christoffel symbols eq. 5.55,
# B/C split eqs. 5.56-5.58, gravity eq. 5.63/5.64).  Units: SI (m, kg, kg m^2, rad, N m).
# q1 = theta1, q2 = theta2 (relative), both axes parallel to z0; planar motion in the x0-y0 plane.
# Book geometry: "the center of mass for the first link is located on the second joint axis at a distance l1
# from the fixed origin"; l2 = distance from joint axis 2 to C2:  p_C1 = l1 (C1, S1, 0),
# p_C2 = (l1 C1 + l2 C12, l1 S1 + l2 S12, 0).  So link 1's joint-to-joint length is l1 as well.
# Gravity is the book's g = (0, -g, 0) with g = 9.81 m/s^2 (the book's g is a symbol).
# Khatib uses Craig's modified DH, so this file does too (frame i on joint axis i, x_i along link i).
# Inertia: book tensors diag(Ixx_i, Iyy_i, Izz_i) in frame i (z_i normal to the plane of motion); only Izz_i
# enters the planar equations of motion.  No end-effector length is given in the book (no tool here).
name: khatib_rr
convention: modified
gravity: [0, -9.81, 0]
parameters:
  m1: 2.0
  m2: 1.0
  l1: 0.3
  l2: 0.15
  Ixx1: 0.002
  Iyy1: 0.02
  Izz1: 0.02
  Ixx2: 0.001
  Iyy2: 0.01
  Izz2: 0.01
links:
  - name: link1
    joint: revolute
    alpha: 0
    a: 0
    theta: 0
    d: 0
    mass: m1
    com: [l1, 0, 0]        # C1 on joint axis 2, distance l1 from the origin
    inertia: {ixx: Ixx1, iyy: Iyy1, izz: Izz1}
  - name: link2
    joint: revolute
    alpha: 0
    a: l1                  # joint axis 2 at distance l1 from joint axis 1
    theta: 0
    d: 0
    mass: m2
    com: [l2, 0, 0]        # C2 at distance l2 from joint axis 2
    inertia: {ixx: Ixx2, iyy: Iyy2, izz: Izz2}
