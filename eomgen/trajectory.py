"""Joint trajectories for inverse-dynamics runs: the cycloidal rest-to-rest motion of Saha,
*Introduction to Robotics*, eq. 9.36.

For every joint (revolute angle or prismatic length alike, eq. 9.37), from q(0) to q(T) in time T:

    q(t)   = q0 + (qT - q0)/T * (t - T/(2π) sin(2π t/T))      (9.36a)
    q̇(t)   = (qT - q0)/T * (1 - cos(2π t/T))                   (9.36b)
    q̈(t)   = (qT - q0)/T * (2π/T) sin(2π t/T)                  (9.36c)

so velocity and acceleration vanish at both ends.
"""

from __future__ import annotations

import numpy as np

from .errors import EomgenError

TRAJECTORIES = ("cycloidal",)


def time_grid(T: float, dt: float) -> np.ndarray:
    """0, dt, 2 dt, ..., T (T included; the last step is shortened if T is not a multiple of dt)."""
    if not (np.isfinite(T) and T > 0):
        raise EomgenError(f"--T: expected a positive duration in seconds, got {T}")
    if not (np.isfinite(dt) and dt > 0):
        raise EomgenError(f"--dt: expected a positive time step in seconds, got {dt}")
    steps = int(np.floor(T / dt + 1e-9))
    t = dt * np.arange(steps + 1)
    if T - t[-1] > 1e-9 * max(1.0, T):
        t = np.append(t, T)
    t[-1] = T
    return t


def cycloidal(q0, qT, T: float, t):
    """(q, q̇, q̈) of eq. 9.36 at times ``t`` (shape (N,)); each is (N, n)."""
    q0, qT = np.asarray(q0, dtype=float), np.asarray(qT, dtype=float)
    t = np.asarray(t, dtype=float)[:, None]
    rate = (qT - q0) / T
    w = 2 * np.pi / T
    q = q0 + rate * (t - np.sin(w * t) / w)
    qd = rate * (1 - np.cos(w * t))
    qdd = rate * w * np.sin(w * t)
    return q, qd, qdd


def torque_profile(model, q0, qT, T: float = 10.0, dt: float = 0.01, module=None):
    """Inverse dynamics along the cycloidal trajectory: (t, q, q̇, q̈, τ), τ from the generated NumPy code."""
    n = model.dof
    q0, qT = np.asarray(q0, dtype=float).reshape(-1), np.asarray(qT, dtype=float).reshape(-1)
    for name, v in (("--q0", q0), ("--qT", qT)):
        if v.size != n:
            raise EomgenError(f"{name}: expected {n} comma-separated values (one per joint), got {v.size}")
    if module is None:
        from .simulate import generated_module

        module = generated_module(model, ("inverse_dynamics",))
    t = time_grid(T, dt)
    q, qd, qdd = cycloidal(q0, qT, T, t)
    return t, q, qd, qdd, module.inverse_dynamics(q, qd, qdd)
