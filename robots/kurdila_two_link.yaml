# Kurdila & Ben-Tzvi, "Dynamics and Control of Robotic Systems",
# Example 5.15 (two-link arm of Examples 5.5/5.7 described with the DH convention): Table 5.1 DH parameters,
# relative angles Theta1, Theta2 (eq. 5.19), kinetic/potential energy T, V, mass matrix M and right-hand side n
# (equations of motion M qdd = n, conservative: no actuation in the book).  Units: SI (m, kg, rad, N m).
# Massless bars of length L1, L2 with point masses m1, m2 at their tips (Example 5.5); y0 points up:
# V = m1 g L1 sin(Theta1) + m2 g (L1 sin(Theta1) + L2 sin(Theta1 + Theta2)), so gravity = (0, -g, 0) with
# g = 9.81 m/s^2 (the book's g is a symbol).  q1 = Theta1, q2 = Theta2.
name: kurdila_two_link
convention: standard
gravity: [0, -9.81, 0]
parameters:
  m1: 1.0
  m2: 1.0
  L1: 0.5
  L2: 0.4
links:
  - name: bar1
    joint: revolute
    d: 0
    theta: 0
    a: L1
    alpha: 0
    mass: m1
    com: [0, 0, 0]         # point mass m1 at the tip of bar 1 (origin of DH frame 1)
  - name: bar2
    joint: revolute
    d: 0
    theta: 0
    a: L2
    alpha: 0
    mass: m2
    com: [0, 0, 0]         # point mass m2 at the tip of bar 2 (origin of DH frame 2)
