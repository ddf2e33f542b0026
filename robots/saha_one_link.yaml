# Source: S. K. Saha, "Recursive Robot Dynamics"
# (Introduction to Robotics, ch. 9), Example 9.1 "One-link Planar Arm" (Fig. 9.3), Eqs. (9.23a-f), (9.24a-d).
# Units: SI (m, kg, kg m^2, m/s^2, rad).
# Saha's DH parameters (b_i, theta_i, a_i, alpha_i) are standard (distal) DH: b_i = d. His "frame i+1" is
# the frame of link i, i.e. frame 1 of this file (origin at the tip of the link).
# The book is symbolic in a (link length) and m (mass); the defaults a = 0.3 m, m = 0.5 kg are our choice
# (same as link 1 of Table 9.2), not the book's.
# Mass centre at mid-length: [d]_1 = [a c/2, a s/2, 0] (Eq. 9.23b), i.e. com = -r = [-a/2, 0, 0] in frame 1.
# Inertia about C in the link frame: (m a^2/12) diag(0, 1, 1) (Eq. 9.23c, thin rod along x).
# Gravity: Eq. (9.24d) gives the gravity force [f]_1 = [m g, 0, 0]^T, i.e. gravity acts along +X of the base
# frame (the arm hangs along +X at theta = 0), so tau_gravity = (1/2) m g a sin(theta) (Eq. 9.24c).
# Book result: I = m a^2/3 (9.23f), C = 0 (9.24a). Note: the MuPAD output of Example 9.2 (Fig. 9.4) prints
# "thdd a^2 m / 2" -- a typo/transcription error; its own inputs (izz = m a^2/12, d = a/2) give m a^2/3.
name: saha_one_link
convention: standard
gravity: [9.81, 0, 0]
parameters:
  a: 0.3
  m: 0.5
links:
  - name: link1
    joint: revolute
    a: a
    alpha: 0
    d: 0
    theta: 0
    mass: m
    com: ["-a/2", 0, 0]
    inertia: {ixx: 0, iyy: "m*a**2/12", izz: "m*a**2/12", ixy: 0, ixz: 0, iyz: 0}
