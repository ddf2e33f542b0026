"""Point-to-point, minimum-effort motion of a shipped robot with casadi.Opti + IPOPT on eomgen's dynamics.

Direct multiple shooting: states x = (q, qd) at N + 1 nodes, piecewise-constant torques on N intervals,
one RK4 step (or ``substeps`` of them) of the generated forward dynamics per interval as an equality
constraint, rest-to-rest boundary conditions, box limits on the torques. Cost: the integral of |tau|^2.
IPOPT gets exact first and second derivatives, which CasADi computes through the straight-line SX graph.

    python docs/examples/ocp_point_to_point.py robots/saha_planar3r.yaml --png planar3r.png
    python docs/examples/ocp_point_to_point.py robots/saha_puma.yaml --nodes 40 --png puma.png
    python docs/examples/ocp_point_to_point.py robots/ur5.urdf --q0 0,-1.57,0,0,0,0 --qT 1,-1,1,0,0.5,0 --T 2

A robot with a task in ``TASKS`` uses it unless the command line overrides parts of it; any other robot needs
``--q0`` and ``--qT`` (``--T`` defaults to 1 s; torque and speed limits are optional). A robot it cannot handle
(unreadable, a missing task, vectors of the wrong length) is one error line and exit status 2.

Needs eomgen (for ``eomgen.casadi_functions``; a generated ``<name>_casadi.py`` module works the same way),
casadi (IPOPT ships with it) and, for the plot, matplotlib.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

import eomgen

PI = np.pi
# Per robot (by model name): start and goal joint positions [rad], duration [s], torque limits [N m],
# joint speed limits [rad/s] (without them a minimum-effort arm whips its light outer links around), RK4 steps
# per interval (the light outer links of the planar arm are fast: 4 steps keep the integration error small).
TASKS = {
    # Saha's three-link planar arm (gravity -y): from hanging straight down to a raised, folded pose.
    "saha_planar3r": dict(q0=[-PI / 2, 0.0, 0.0], qf=[PI / 4, PI / 4, -PI / 2], T=2.0, tau_max=[3.0, 1.2, 0.5], qd_max=3.0,
                          substeps=4),
    # Saha's PUMA (gravity -z): a large shoulder/elbow/wrist motion; limits of the order of a PUMA 560's.
    "saha_puma": dict(
        q0=[0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        qf=[PI / 2, -PI / 4, PI / 4, PI / 3, -PI / 3, PI / 2],
        T=1.0,
        tau_max=[97.6, 186.4, 89.4, 24.2, 20.1, 21.3],
        qd_max=4.0,
        substeps=1,
    ),
}


@dataclass
class Result:
    robot: str
    t: np.ndarray  # (N + 1,) node times
    q: np.ndarray  # (N + 1, n)
    qd: np.ndarray  # (N + 1, n)
    tau: np.ndarray  # (N, n), constant on [t_k, t_k+1)
    tau_max: np.ndarray
    q0: np.ndarray
    qf: np.ndarray
    substeps: int
    cost: float
    stats: dict

    @property
    def success(self) -> bool:
        return bool(self.stats.get("success")) and self.stats.get("return_status") == "Solve_Succeeded"


def rk4_step(f, x, u, h):
    """One classical Runge–Kutta step of x' = f(x, u) with u held constant."""
    k1 = f(x, u)
    k2 = f(x + h / 2 * k1, u)
    k3 = f(x + h / 2 * k2, u)
    k4 = f(x + h * k3, u)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def interval_map(forward_dynamics, h: float, substeps: int) -> ca.Function:
    """x_{k+1} = F(x_k, u_k): ``substeps`` RK4 steps of the forward dynamics over one interval of length h."""
    n = forward_dynamics.size1_in("q")
    x, u = ca.SX.sym("x", 2 * n), ca.SX.sym("u", n)
    xdot = ca.Function("xdot", [x, u], [ca.vertcat(x[n:], forward_dynamics(x[:n], x[n:], u))])
    y = x
    for _ in range(substeps):
        y = rk4_step(xdot, y, u, h / substeps)
    return ca.Function("F", [x, u], [y], ["x", "u"], ["x_next"])


def task_for(model, **overrides) -> dict:
    """The task of ``model``: ``TASKS[model.name]`` (if any) with the ``overrides`` that are not None; q0, qf and T
    are required, tau_max/qd_max optional (None: unbounded). Raises :class:`eomgen.EomgenError` naming what is
    missing or of the wrong length."""
    task = dict(TASKS.get(model.name, {}))
    task.update({k: v for k, v in overrides.items() if v is not None})
    missing = [flag for key, flag in (("q0", "--q0"), ("qf", "--qT"), ("T", "--T")) if key not in task]
    if missing:
        raise eomgen.EomgenError(
            f"no task for robot {model.name!r} (built-in tasks: {', '.join(TASKS)}); give {' and '.join(missing)}, "
            f"e.g. --q0 {','.join(['0'] * model.dof)} --qT {','.join(['0.5'] * model.dof)} --T 1")
    for key, flag in (("q0", "--q0"), ("qf", "--qT"), ("tau_max", "--tau-max")):
        if task.get(key) is not None and len(task[key]) != model.dof:
            raise eomgen.EomgenError(f"{flag}: expected {model.dof} values for {model.name!r} ({model.dof} DOF), "
                                     f"got {len(task[key])}")
    if not float(task["T"]) > 0:
        raise eomgen.EomgenError(f"--T: expected a positive duration, got {task['T']}")
    return task


def solve(robot, intervals=50, substeps=None, task=None, print_level=0, tol=1e-9) -> Result:
    """Solve the point-to-point problem of ``TASKS[model.name]`` (or ``task``) for a robot file or model."""
    model = robot if isinstance(robot, eomgen.RobotModel) else eomgen.load_robot(robot)
    task = task_for(model) if task is None else dict(task)
    if int(intervals) < 1:
        raise eomgen.EomgenError(f"--nodes: expected at least 1 shooting interval, got {intervals}")
    funcs = eomgen.casadi_functions(model, numeric=True, names=["forward_dynamics", "gravity"])
    fd, grav = funcs["forward_dynamics"], funcs["gravity"]
    n = model.dof
    q0, qf = np.asarray(task["q0"], float), np.asarray(task["qf"], float)
    tau_max = np.full(n, np.inf) if task.get("tau_max") is None else np.asarray(task["tau_max"], float)
    N, T = int(intervals), float(task["T"])
    h = T / N
    substeps = int(task.get("substeps", 1) if substeps is None else substeps)
    F = interval_map(fd, h, substeps)

    opti = ca.Opti()
    X = opti.variable(2 * n, N + 1)
    U = opti.variable(n, N)
    opti.minimize(h * ca.sumsqr(U))
    opti.subject_to(X[:, 0] == np.concatenate([q0, np.zeros(n)]))
    opti.subject_to(X[:, N] == np.concatenate([qf, np.zeros(n)]))
    opti.subject_to(F.map(N)(X[:, :N], U) == X[:, 1:])  # the multiple-shooting continuity constraints
    if np.isfinite(tau_max).any():
        opti.subject_to(opti.bounded(-tau_max, U, tau_max))
    if task.get("qd_max") is not None:
        qd_max = np.broadcast_to(np.asarray(task["qd_max"], float), (n,))
        opti.subject_to(opti.bounded(-qd_max, X[n:, :], qd_max))

    # Initial guess: a straight line in joint space, holding torques along it (clipped to the limits).
    s = np.linspace(0.0, 1.0, N + 1)
    q_guess = q0[None, :] + s[:, None] * (qf - q0)[None, :]
    opti.set_initial(X[:n, :], q_guess.T)
    opti.set_initial(X[n:, :], np.tile(((qf - q0) / T)[:, None], (1, N + 1)))
    g_guess = np.column_stack([np.array(grav(q_guess[k])).ravel() for k in range(N)])
    opti.set_initial(U, np.clip(g_guess, -tau_max[:, None], tau_max[:, None]))

    opti.solver(
        "ipopt",
        {"print_time": False, "error_on_fail": False},
        {"print_level": print_level, "tol": tol, "constr_viol_tol": tol, "max_iter": 500, "sb": "yes"},
    )
    sol = opti.solve()
    Xs = np.array(sol.value(X)).reshape(2 * n, N + 1)
    Us = np.array(sol.value(U)).reshape(n, N)
    return Result(
        robot=model.name,
        t=np.linspace(0.0, T, N + 1),
        q=Xs[:n].T,
        qd=Xs[n:].T,
        tau=Us.T,
        tau_max=tau_max,
        q0=q0,
        qf=qf,
        substeps=substeps,
        cost=float(sol.value(opti.f)),
        stats=dict(sol.stats()),
    )


def plot(result: Result, path) -> Path:
    """Joint positions, velocities and torques (with limits) against time, saved as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = result.q.shape[1]
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    for j in range(n):
        color = f"C{j}"
        axes[0].plot(result.t, result.q[:, j], color=color, label=f"q{j + 1}")
        axes[1].plot(result.t, result.qd[:, j], color=color, label=f"qd{j + 1}")
        axes[2].step(result.t, np.append(result.tau[:, j], result.tau[-1, j]), where="post", color=color, label=f"tau{j + 1}")
        for sign in (-1, 1) if np.isfinite(result.tau_max[j]) else ():
            axes[2].axhline(sign * result.tau_max[j], color=color, linestyle=":", linewidth=0.8)
    axes[0].set_ylabel("q [rad]")
    axes[1].set_ylabel("qd [rad/s]")
    axes[2].set_ylabel("tau [N m]")
    axes[2].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize="small", ncol=min(n, 6))
    status = result.stats.get("return_status")
    fig.suptitle(f"{result.robot}: minimum-effort point-to-point motion ({len(result.tau)} intervals, {status})")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    from eomgen.cli import _vector_arg, join_vector_values  # comma-separated vectors such as -pi/2,0,0.5

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robot", help=f"robot file (DH YAML or URDF); built-in tasks for {', '.join(TASKS)}")
    parser.add_argument("--base", metavar="LINK", help="URDF: first link of the chain")
    parser.add_argument("--tip", metavar="LINK", help="URDF: last link of the chain")
    parser.add_argument("--q0", type=_vector_arg, help="start joint positions, comma-separated [rad | m]")
    parser.add_argument("--qT", type=_vector_arg, help="goal joint positions, comma-separated [rad | m]")
    parser.add_argument("--T", type=float, help="duration [s] (default: the task's, else 1)")
    parser.add_argument("--tau-max", type=_vector_arg, help="torque limits per joint (default: the task's, else none)")
    parser.add_argument("--qd-max", type=float, help="joint speed limit (default: the task's, else none)")
    parser.add_argument("--nodes", type=int, default=50, help="shooting intervals, i.e. torque nodes (default 50)")
    parser.add_argument("--substeps", type=int, help="RK4 steps per interval (default: the task's, else 1)")
    parser.add_argument("--png", help="write the plot here (default: <robot>_ocp.png)")
    parser.add_argument("--verbose", action="store_true", help="IPOPT iteration log")
    args = parser.parse_args(join_vector_values(list(sys.argv[1:] if argv is None else argv)))
    try:
        model = eomgen.load_robot(args.robot, base=args.base, tip=args.tip)
        T = args.T if args.T is not None or model.name in TASKS else 1.0
        task = task_for(model, q0=args.q0, qf=args.qT, T=T, tau_max=args.tau_max, qd_max=args.qd_max)
        result = solve(model, args.nodes, args.substeps, task, print_level=5 if args.verbose else 0)
    except eomgen.EomgenError as exc:
        print(f"{parser.prog}: error: {exc}", file=sys.stderr)
        return 2
    print(f"{result.robot}: {result.stats['return_status']} after {result.stats['iter_count']} iterations, "
          f"cost {result.cost:.6g} N^2 m^2 s")
    if np.isfinite(result.tau_max).all():
        print(f"peak |tau| / limit: {np.round(np.abs(result.tau).max(axis=0) / result.tau_max, 3)}")
    path = plot(result, args.png or f"{result.robot}_ocp.png")
    print(f"plot: {path}")
    return 0 if result.success else 1


if __name__ == "__main__":
    raise SystemExit(main())
