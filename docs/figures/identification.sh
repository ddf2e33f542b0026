#!/bin/sh
# Regenerates the figures and numbers of docs/identification.md: the end-to-end identification of the UR5.
# Run from the repository root:  sh docs/figures/identification.sh     (needs: pip install -e ".[identify,plot]")
set -e
R=robots/ur5.urdf
F=docs/figures
W=${TMPDIR:-/tmp}/eomgen-identification
mkdir -p $W

# 1. an optimised excitation trajectory (URDF position and velocity limits, |qdd| <= 5 rad/s^2 by default)
eomgen excite $R --period 10 --harmonics 5 --csv $W/traj.csv --plot $F/identification_excitation.png --quiet
# 2. the "measured" torques: inverse dynamics along it plus Gaussian noise (N m, per joint)
eomgen torques $R --trajectory $W/traj.csv --noise 0.5,0.5,0.3,0.05,0.05,0.05 --seed 1 --csv $W/log.csv --quiet
# 3. identification: OLS/WLS base parameters, physically consistent standard parameters, identified URDF
eomgen identify $R --data $W/log.csv --physical --json $W/identified.json --out $W/ur5_identified.urdf --quiet
# 4. compare: estimation errors in standard deviations, and the identified robot's torques on a new trajectory
python - "$W" <<'PY'
import json, sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from eomgen import load_robot
from eomgen.identification.regressors import Regressors
from eomgen.trajectory import cycloidal, time_grid
from eomgen.checks.reference import ReferenceDynamics

W = sys.argv[1]
model = load_robot("robots/ur5.urdf")
reg = Regressors.of(model)
est = json.load(open(f"{W}/identified.json"))["base_parameters"]
beta = np.array([est[n]["value"] for n in reg.names]); std = np.array([est[n]["std"] for n in reg.names])
z = (beta - reg.base_values) / std
fig, ax = plt.subplots(figsize=(9, 3.2))
ax.bar(np.arange(1, len(z) + 1), z, color="tab:blue")
for y in (-2, 2):
    ax.axhline(y, color="gray", lw=0.8, ls="--")
ax.set_xlabel("base parameter k (order of BASE_PARAMETERS)")
ax.set_ylabel(r"$(\hat\beta_k - \beta_k)/\hat\sigma_k$")
ax.set_title(f"UR5: weighted LS errors in estimated standard deviations ({np.mean(np.abs(z) < 2):.0%} within 2 sigma)")
fig.tight_layout(); fig.savefig("docs/figures/identification_errors.png", dpi=110); plt.close(fig)

# validation on a trajectory not used for identification: cycloidal, every joint 0 -> 1 rad in 4 s
t = time_grid(4.0, 0.02)
q, qd, qdd = cycloidal(np.zeros(6), np.ones(6), 4.0, t)
true = ReferenceDynamics(model); ident = ReferenceDynamics(load_robot(f"{W}/ur5_identified.urdf"))
tau = np.array([true.rnea(*s) for s in zip(q, qd, qdd)]); tau_i = np.array([ident.rnea(*s) for s in zip(q, qd, qdd)])
fig, axes = plt.subplots(6, 1, sharex=True, figsize=(7, 9))
for j, ax in enumerate(axes):
    ax.plot(t, tau[:, j], lw=2.2, label="robot file (truth)")
    ax.plot(t, tau_i[:, j], "--", lw=1.4, label="identified URDF")
    ax.set_ylabel(f"$\\tau_{j + 1}$ [N m]"); ax.grid(alpha=0.3)
axes[0].legend(loc="upper right", fontsize=8); axes[-1].set_xlabel("time t [s]")
fig.suptitle("UR5: torques of the identified robot file on a validation trajectory")
fig.tight_layout(); fig.savefig("docs/figures/identification_validation.png", dpi=110); plt.close(fig)
print("max |tau_identified - tau_true| per joint:", np.abs(tau_i - tau).max(axis=0).round(4))
PY
