# Synthetic test robot (no literature source): 3-link planar RRR arm moving in the x0-y0 plane (vertical, y0 up,
# gravity (0, -9.81, 0) m/s^2), standard DH. Every inertial parameter is symbolic: masses m_i, centre-of-mass
# coordinates cx_i, cy_i, cz_i in DH frame i (origin on joint axis i+1), and all six inertia entries about the
# COM in frame-i axes (Ixx_i, Iyy_i, Izz_i, Ixy_i, Ixz_i, Iyz_i); link lengths l_i are symbolic too.
# Defaults are physically plausible (positive-definite inertia obeying the triangle inequality).
# Units: SI (m, kg, kg m^2, rad, N m).
name: symbolic_planar3r
convention: standard
gravity: [0, -9.81, 0]
parameters:
  l1: 0.4
  l2: 0.3
  l3: 0.2
  m1: 3.0
  m2: 2.0
  m3: 1.0
  cx1: -0.2
  cy1: 0.01
  cz1: 0.005
  cx2: -0.15
  cy2: -0.01
  cz2: 0.004
  cx3: -0.1
  cy3: 0.005
  cz3: -0.003
  Ixx1: 0.004
  Iyy1: 0.04
  Izz1: 0.042
  Ixy1: 0.001
  Ixz1: 0.0005
  Iyz1: -0.0003
  Ixx2: 0.002
  Iyy2: 0.015
  Izz2: 0.016
  Ixy2: -0.0008
  Ixz2: 0.0002
  Iyz2: 0.0004
  Ixx3: 0.001
  Iyy3: 0.004
  Izz3: 0.0045
  Ixy3: 0.0003
  Ixz3: -0.0001
  Iyz3: 0.0002
links:
  - name: link1
    joint: revolute
    a: l1
    alpha: 0
    d: 0
    theta: 0
    mass: m1
    com: [cx1, cy1, cz1]
    inertia: {ixx: Ixx1, iyy: Iyy1, izz: Izz1, ixy: Ixy1, ixz: Ixz1, iyz: Iyz1}
  - name: link2
    joint: revolute
    a: l2
    alpha: 0
    d: 0
    theta: 0
    mass: m2
    com: [cx2, cy2, cz2]
    inertia: {ixx: Ixx2, iyy: Iyy2, izz: Izz2, ixy: Ixy2, ixz: Ixz2, iyz: Iyz2}
  - name: link3
    joint: revolute
    a: l3
    alpha: 0
    d: 0
    theta: 0
    mass: m3
    com: [cx3, cy3, cz3]
    inertia: {ixx: Ixx3, iyy: Iyy3, izz: Izz3, ixy: Ixy3, ixz: Ixz3, iyz: Iyz3}
