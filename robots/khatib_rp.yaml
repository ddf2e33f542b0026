# Khatib, "Dynamics" (Springer Handbook of Robotics, ch. "Dynamics"), section 5.3.4
# "Example: 2-DOF RP Manipulator" (Figure 5.9; mass matrix from eq. 5.51, Christoffel symbols eq. 5.55,
# B/C split eqs. 5.56-5.58, gravity eq. 5.63/5.64).  Units: SI (m, kg, kg m^2, rad, N, N m).
# q1 = theta1 (revolute, about the vertical z0 axis), q2 = d2 (prismatic, radial, in the x0-y0 plane).
# Book geometry: C1 at distance l1 from joint axis 1, C2 at distance d2 from joint axis 1 (p_C1 = l1 (C1, S1, 0),
# p_C2 = d2 (C1, S1, 0)); gravity is the book's g = (0, -g, 0) with g = 9.81 m/s^2 (the book's g is a symbol).
# Khatib uses Craig's modified DH, so this file does too. Frame 1 is rotated by -pi/2 (theta offset) so that
# the prismatic axis z2 = y1 is the radial direction (C1, S1, 0) at q1 = theta1.
# Inertia mapping: the book writes diagonal tensors diag(Ixx_i, Iyy_i, Izz_i) and uses Izz_i as the moment about
# the axis normal to the plane of motion (parallel to joint axis 1).  Here book-x = the link's radial (long)
# axis, book-y = the in-plane transverse axis, book-z = the plane normal, expressed in the DH frames below.
# Ixx_i, Iyy_i do not enter the planar equations of motion.
name: khatib_rp
convention: modified
gravity: [0, -9.81, 0]
parameters:
  m1: 2.0
  m2: 1.0
  l1: 0.25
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
    theta: "-pi/2"         # x1 tangential (S1, -C1, 0), y1 radial (C1, S1, 0), z1 = z0
    d: 0
    mass: m1
    com: [0, l1, 0]        # C1 at distance l1 from joint axis 1, along the radial direction y1
    inertia: {ixx: Iyy1, iyy: Ixx1, izz: Izz1}
  - name: link2
    joint: prismatic
    alpha: "-pi/2"         # z2 = y1 (radial): joint 2 slides along the arm
    a: 0
    theta: 0
    d: 0                   # q2 = d2 = distance of frame 2 origin (= C2) from joint axis 1
    mass: m2
    com: [0, 0, 0]         # C2 at distance d2 from joint axis 1
    inertia: {ixx: Iyy2, iyy: Izz2, izz: Ixx2}   # y2 = -z0 (plane normal), z2 radial, x2 tangential
