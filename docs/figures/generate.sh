#!/bin/sh
# Regenerates every figure of docs/simulation.md (Saha, Introduction to Robotics, ch. 9, Figs. 9.7-9.19).
# Run from the repository root:  sh docs/figures/generate.sh      (needs: pip install -e ".[plot]")
set -e
R=robots
F=docs/figures

# Fig. 9.7: the cycloidal joint trajectory of eq. 9.36 (T = 10 s, 0 -> pi), positions/velocities/accelerations
python - <<'PY'
from eomgen.plotting import plot_trajectory
from eomgen.trajectory import cycloidal, time_grid
import numpy as np
t = time_grid(10.0, 0.01)
q, qd, qdd = cycloidal([0.0], [np.pi], 10.0, t)
plot_trajectory("docs/figures/fig9_07_cycloidal_trajectory.png", t, q, qd, qdd, [False],
                "Eq. 9.36: cycloidal trajectory, q(0) = 0, q(T) = pi, T = 10 s (every joint)")
PY

# Figs. 9.8, 9.11, 9.13, 9.15: joint torques along the trajectory (Examples 9.4-9.7)
eomgen torques $R/saha_planar3r.yaml --trajectory cycloidal --q0 0,0,0 --qT pi,pi,pi --T 10 --plot $F/fig9_08_planar3r_torques.png --quiet
eomgen torques $R/saha_puma.yaml --trajectory cycloidal --q0 0,0,0,0,0,0 --qT pi,pi,pi,pi,pi,pi --T 10 --plot $F/fig9_11_puma_torques.png --quiet
eomgen torques $R/saha_stanford.yaml --trajectory cycloidal --q0=0,-pi/2,0.635,0,pi,pi --qT=pi/3,-5*pi/6,0.735,pi/3,5*pi/6,5*pi/6 --T 10 --plot $F/fig9_13_stanford_torques.png --quiet
eomgen torques $R/saha_kuka_kr5.yaml --trajectory cycloidal --q0 0,0,0,0,0,0 --qT pi/3,pi/3,pi/3,pi/3,pi/3,pi/3 --T 10 --plot $F/fig9_15_kuka_torques.png --quiet

# Figs. 9.16-9.19: free fall from rest (Examples 9.8-9.11), zero torque, adaptive RK45
eomgen simulate $R/saha_planar3r.yaml --q0 0,0,0 --qd0 0,0,0 --T 5 --dt 0.01 --plot $F/fig9_16_planar3r_free_fall.png --quiet
eomgen simulate $R/saha_puma.yaml --q0 0,0,0,0,0,0 --qd0 0,0,0,0,0,0 --T 5 --dt 0.01 --plot $F/fig9_17_puma_free_fall.png --quiet
eomgen simulate $R/saha_stanford.yaml --q0=0,-pi/2,0.635,0,pi,pi --qd0 0,0,0,0,0,0 --T 2 --dt 0.01 --plot $F/fig9_18_stanford_free_fall.png --quiet
eomgen simulate $R/saha_kuka_kr5.yaml --q0 0,0,0,0,0,0 --qd0 0,0,0,0,0,0 --T 5 --dt 0.01 --plot $F/fig9_19_kuka_free_fall.png --quiet
