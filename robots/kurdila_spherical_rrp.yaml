# Kurdila & Ben-Tzvi, "Dynamics and Control of Robotic Systems",
# spherical RRP robot of Examples 6.6-6.10 (Figures 6.8 "Spherical robot frames", 6.9 "center of mass offsets";
# same robot as Problem 5.30, Figures 5.34/5.35, lumped-mass model).  Closed forms: generalized mass matrix M
# and nonlinear vector n in Example 6.6 (tau = M v - n, i.e. M qdd = tau + n), M, dV/dq and the matrix C in
# Example 6.10 (eq. 6.39).  Parameter values of Example 6.6: m1 = m2 = m3 = 10 kg, d_pq = 0.1 m, y_qc2 = 0.05 m.
# Units: SI (m, kg, rad, N m, N).  q1 = theta1, q2 = theta2, q3 = d_qr.
# The figures are not in the book; the geometry is reconstructed from M and dV/dq (which it reproduces exactly):
# joint 1 is vertical (z0 up, gravity (0, 0, -g), g = 9.81 m/s^2; the book's g is a symbol); joint 2's axis is
# horizontal and intersects joint axis 1 at p; point q lies on joint axis 2 at distance d_pq from p; the prismatic
# joint 3 slides from q perpendicular to joint axis 2, hanging straight down at theta2 = 0 (r - q = d_qr (0, sin
# theta2, -cos theta2) in the frame rotating with link 1).  Lumped masses (no rotary inertia): m1 on joint axis 1,
# m2 on joint axis 2 at distance y_qc2 from q towards p, m3 at the tip r.
name: kurdila_spherical_rrp
convention: standard
gravity: [0, 0, -9.81]
parameters:
  m1: 10
  m2: 10
  m3: 10
  d_pq: 0.1
  y_qc2: 0.05
links:
  - name: link1
    joint: revolute
    theta: "pi/2"          # z1 = (C1, S1, 0): joint axis 2, horizontal; y1 = z0
    d: 0
    a: 0
    alpha: "pi/2"
    mass: m1
    com: [0, 0, 0]         # on joint axis 1 (point p)
  - name: link2
    joint: revolute
    theta: 0
    d: d_pq                # frame 2 origin at q, distance d_pq along joint axis 2 from p
    a: 0
    alpha: "pi/2"          # z2 = direction of the prismatic joint; y2 = z1 (joint axis 2, pointing away from p)
    mass: m2
    com: [0, "-y_qc2", 0]  # on joint axis 2, y_qc2 from q towards p (distance d_pq - y_qc2 from joint axis 1)
  - name: link3
    joint: prismatic
    theta: 0
    d: 0                   # q3 = d_qr = distance q -> r
    a: 0
    alpha: 0
    mass: m3
    com: [0, 0, 0]         # point mass at the tip r
