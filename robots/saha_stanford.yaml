# Source: S. K. Saha, "Recursive Robot Dynamics"
# (Introduction to Robotics, ch. 9), Example 9.6 "Inverse Dynamics of Stanford Arm" (Fig. 9.12), Table 9.4
# (a) DH parameters, (b) mass and inertia parameters; prismatic trajectory Eq. (9.37). No closed forms (plots only).
# Units: SI (m, kg, kg m^2, m/s^2, rad).
# Saha's DH (b_i, theta_i, a_i, alpha_i) is standard (distal) DH with b_i = d; his link-i frame (frame i+1) is
# frame i here. Joint variables ("JV [initial value]") carry constant offset 0: theta_2 JV [-pi/2],
# b_3 JV [0.635 m] (prismatic -> d offset 0, q3 = b3), theta_5 JV [pi], theta_6 JV [pi]; the bracketed values
# are only the initial configuration of Examples 9.6/9.10, not offsets.
# COM: Saha's r_i = vector from C_i to O_{i+1} in the link frame, so com = -r_i.
# FLAG link 6: r_6 = [0, 0, -0.2] -> com = [0, 0, +0.2], i.e. 0.2 m BEYOND the frame-6 origin, which is already
#   b6 = 0.432 m past the wrist centre (the tool tip). No reading of r fits well (com = +r would put it 0.232 m
#   past the wrist); transcribed as given under the com = -r rule.
# Inertia (Table 9.4(b), products all 0) about C_i, link frame. PSD; links 1, 2 and 6 sit exactly ON the
#   triangle-inequality boundary (0.02 = 0.01 + 0.01; 0.06 = 0.05 + 0.01; 0.003 = 0.001 + 0.002), i.e. a flat
#   (lamina-like) body -- physically admissible, kept as given.
# Gravity: not stated; base Z vertical up -> [0, 0, -9.81] (consistent with Ex. 9.10: joint 3 slides out once
#   joint 2 turns past 90 deg from theta_2(0) = -pi/2).
name: saha_stanford
convention: standard
gravity: [0, 0, -9.81]
links:
  - name: link1
    joint: revolute
    d: 0.762
    theta: 0
    a: 0
    alpha: "-pi/2"
    mass: 9
    com: [0, 0.1, 0]               # r = [0, -0.1, 0]
    inertia: {ixx: 0.01, iyy: 0.02, izz: 0.01, ixy: 0, ixz: 0, iyz: 0}
  - name: link2
    joint: revolute
    d: 0.393
    theta: 0                       # JV [-pi/2]: initial value, not an offset
    a: 0
    alpha: "pi/2"
    mass: 6
    com: [0, 0, 0]                 # r = 0
    inertia: {ixx: 0.05, iyy: 0.06, izz: 0.01, ixy: 0, ixz: 0, iyz: 0}
  - name: link3
    joint: prismatic
    d: 0                           # b3 = JV [0.635]
    theta: 0
    a: 0
    alpha: 0
    mass: 4
    com: [0, 0, 0]                 # r = 0
    inertia: {ixx: 0.4, iyy: 0.4, izz: 0.01, ixy: 0, ixz: 0, iyz: 0}
  - name: link4
    joint: revolute
    d: 0.227
    theta: 0
    a: 0
    alpha: "-pi/2"
    mass: 1
    com: [0, 0.1, 0]               # r = [0, -0.1, 0]
    inertia: {ixx: 0.001, iyy: 0.001, izz: 0.0005, ixy: 0, ixz: 0, iyz: 0}
  - name: link5
    joint: revolute
    d: 0
    theta: 0                       # JV [pi]
    a: 0
    alpha: "-pi/2"
    mass: 0.6
    com: [0, 0, 0.06]              # r = [0, 0, -0.06]
    inertia: {ixx: 0.0005, iyy: 0.0005, izz: 0.0002, ixy: 0, ixz: 0, iyz: 0}
  - name: link6
    joint: revolute
    d: 0.432
    theta: 0                       # JV [pi]
    a: 0
    alpha: 0
    mass: 0.5
    com: [0, 0, 0.2]               # r = [0, 0, -0.2]  FLAG: beyond the tool tip (see header)
    inertia: {ixx: 0.003, iyy: 0.001, izz: 0.002, ixy: 0, ixz: 0, iyz: 0}
