"""Operation counts of the identification functions beside SymPyBotics' published figures (``eomgen bench``).

The issue's anchors, measured side by side by the issue's author with all 60 inertial parameters symbolic in
the linear form: SymPyBotics' inverse dynamics τ costs 378 mul / 319 add on Corke's modified-DH PUMA 560 and
520 / 421 on the ``saha_puma`` geometry (standard DH); its regressor Y 961 mul / 644 add. eomgen's
``inverse_dynamics_base`` takes the base parameters β as a run-time input (so it is the function a user evaluates
after identification, and comparable to a τ with symbolic parameters); the goals are ≤ 0.6 of SymPyBotics' τ and,
for the full regressor, ≤ 0.7 of SymPyBotics' regressor. Inertial values do not enter either count (the regressor
depends only on the kinematics; β is an input), so the Corke geometry below carries placeholder inertials.
"""

from __future__ import annotations

from ..pipeline import derive
from ..robot import load_robot
from ..robot.dh import _Context, build_dh_model
from ..robot.joints import Revolute

CORKE_PUMA560_MDH = {
    "name": "corke_puma560_mdh",
    "convention": "modified",
    "links": [  # Corke, Robotics Toolbox, mdl_puma560akb (modified DH: a_{i-1}, alpha_{i-1}, d_i)
        {"joint": Revolute.name, "a": 0, "alpha": 0, "d": 0},
        {"joint": Revolute.name, "a": 0, "alpha": "-pi/2", "d": 0.2435},
        {"joint": Revolute.name, "a": 0.4318, "alpha": 0, "d": -0.0934},
        {"joint": Revolute.name, "a": -0.0203, "alpha": "pi/2", "d": 0.4331},
        {"joint": Revolute.name, "a": 0, "alpha": "-pi/2", "d": 0},
        {"joint": Revolute.name, "a": 0, "alpha": "pi/2", "d": 0},
    ],
}
"""Geometry only; every link gets the same placeholder inertial data (the counts do not depend on it)."""

SYMPYBOTICS = {
    "corke_puma560_mdh": {"tau": (378, 319), "regressor": (961, 644)},
    "saha_puma": {"tau": (520, 421), "regressor": (961, 644)},
}
"""(mul, add) of SymPyBotics' τ (60 symbolic parameters, linear form) and regressor, from the issue."""
TAU_GOAL, REGRESSOR_GOAL = 0.6, 0.7


def _corke_model():
    data = {**CORKE_PUMA560_MDH, "links": [
        {**link, "theta": 0, "mass": 1.0, "com": [0.01, 0.02, 0.03], "inertia": {"ixx": 0.02, "iyy": 0.03, "izz": 0.04}}
        for link in CORKE_PUMA560_MDH["links"]]}
    return build_dh_model(data, _Context("<Corke PUMA 560, modified DH>"))


def identification_ops(saha_puma_path, progress=None) -> dict:
    """{robot: {function: {"mul", "add", "div"}}, "sympybotics": ..., "rows": [goal rows]}."""
    models = {"corke_puma560_mdh": _corke_model(), "saha_puma": load_robot(saha_puma_path)}
    out = {"robots": {}, "sympybotics": SYMPYBOTICS, "rows": []}
    for name, model in models.items():
        if progress:
            progress(f"{name}: identification operation counts")
        d = derive(model.numeric(), numeric=True)
        ops = {}
        for fn in ("inverse_dynamics_regressor", "base_regressor", "inverse_dynamics_base"):
            c = d.routine(fn).op_count()
            ops[fn] = {"mul": c.mul, "add": c.add, "div": c.div}
        ops["base_parameters"] = d.equations.base.count
        # β_k q̈_j, β_k q̇_j, β_k sign(q̇_j): one multiplication and one addition per drive base parameter.
        drives = sum(1 for c in d.equations.base.columns if c.drive)
        ops["inverse_dynamics_base_drive_terms"] = {"mul": drives, "add": drives}
        out["robots"][name] = ops
        for fn, key, goal in (("inverse_dynamics_base", "tau", TAU_GOAL), ("inverse_dynamics_regressor", "regressor", REGRESSOR_GOAL)):
            ref = SYMPYBOTICS[name][key]
            for k, what in enumerate(("mul", "add")):
                ratio = ops[fn][what] / ref[k]
                note = ""
                if fn == "inverse_dynamics_base":
                    rigid = ops[fn][what] - drives
                    note = f"; {drives} of them drive terms, which SymPyBotics' τ has not: rigid-body part {rigid}, {rigid / ref[k]:.2f}"
                out["rows"].append({"what": f"{name}: {fn} {what} vs SymPyBotics {key} ({ref[k]}{note})", "value": ops[fn][what],
                                    "ratio": ratio, "goal": goal, "met": ratio <= goal})
    return out
