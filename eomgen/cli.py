"""The ``eomgen`` command line: generate, check, info, convert, torques, simulate, regenerate, bench.

Every user-facing error is an :class:`EomgenError` and is printed as one line on stderr with a non-zero
exit status; no traceback reaches the user.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from . import __version__
from .errors import EomgenError


class Progress:
    """Per-stage lines with elapsed time on stderr; silent with --quiet."""

    def __init__(self, quiet: bool):
        self.quiet = quiet
        self.t0 = time.perf_counter()

    def __call__(self, stage: str):
        if not self.quiet:
            print(f"[{time.perf_counter() - self.t0:7.2f} s] {stage}", file=sys.stderr, flush=True)


def _load(args):
    from .robot import load_robot

    options = dict(getattr(args, "robot_options", {}))
    for key in ("base", "tip", "gravity"):
        if getattr(args, key, None) is not None:
            options[key] = getattr(args, key)
    return load_robot(args.robot, **options)


def cmd_generate(args) -> int:
    from .emit import Options, generate

    progress = Progress(args.quiet)
    model = _load(args)
    progress(f"loaded {model.name}: {model.dof} DOF, {len(model.parameters)} parameters")
    files = generate(model, args.target, Options(numeric=args.numeric, real=args.real, trig=args.trig), progress=progress)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name, text in sorted(files.items()):
        path = out / name
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text, encoding="utf-8", newline="\n")
        progress(f"wrote {path}")
    return 0


def cmd_check(args) -> int:
    from .check.checks import format_table, run_checks

    progress = Progress(args.quiet)
    model = _load(args)
    if getattr(args, "against", None) == "pinocchio":
        from .check.pinocchio_check import run_pinocchio_checks

        results = run_pinocchio_checks(model, args.base, args.tip, samples=args.samples, seed=args.seed, progress=progress)
        print(f"eomgen check {model.name} against Pinocchio ({model.dof} DOF, {args.samples} random states, seed {args.seed})")
        print(format_table(results))
        return 0 if all(r.passed for r in results) else 1
    results = run_checks(model, samples=args.samples, seed=args.seed, progress=progress)
    print(f"eomgen check {model.name} ({model.dof} DOF, {args.samples} random states, seed {args.seed})")
    print(format_table(results))
    return 0 if all(r.passed for r in results) else 1


def cmd_info(args) -> int:
    from .emit import prepare

    progress = Progress(args.quiet)
    model = _load(args)
    print(f"robot       {model.name}  ({Path(model.source).name}, sha256 {model.source_hash[:16]})")
    print(f"DOF         {model.dof}")
    print("joints      " + ", ".join(f"{b.joint.name}:{b.joint.type}({b.name})" for b in model.bodies))
    if model.parameters:
        print("parameters  " + ", ".join(f"{p.name}={p.default}" for p in model.parameters))
    else:
        print("parameters  none")
    model_used, routines = prepare(model, numeric=args.numeric, progress=progress)
    print(f"\noperation counts ({'numeric' if args.numeric or not model.parameters else 'symbolic'} parameters)")
    print(f"{'function':<18} {'mul':>6} {'add':>6} {'div':>5} {'trig':>5} {'sqrt':>5} {'temps':>6}")
    for r in routines:
        c = r.op_count()
        print(f"{r.name:<18} {c.mul:>6} {c.add:>6} {c.div:>5} {c.trig:>5} {c.sqrt:>5} {len(r.assignments):>6}")
    if not args.no_sizes:
        from .emit.c_build import text_size_report

        print(text_size_report(model_used, routines, args.numeric))
    _print_forward_dynamics_variants(model, routines)
    _print_casadi_sizes(routines)
    return 0


def _print_casadi_sizes(routines):
    """Graph size (``n_instructions()``) of each CasADi SX function built from the same routines."""
    try:
        import casadi  # noqa: F401
    except ImportError:  # pragma: no cover - casadi is a dependency; tolerate a broken install
        print("\nCasADi SX functions: casadi is not importable")
        return
    from .casadi_api import routine_function

    print("\nCasADi SX functions (n_instructions)")
    for r in routines:
        f = routine_function(r)
        print(f"  {r.name:<18} {f.n_instructions():>6}  {f.name()}({', '.join(f.name_in())}) -> {', '.join(f.name_out())}")


def _print_forward_dynamics_variants(model, routines):
    """ABA vs CRBA+LDLᵀ forward dynamics next to Table 9.6 of seed 000 (ReDySim: 135n-116 mul, 131n-123 add)."""
    fd = next((r for r in routines if r.name == "forward_dynamics"), None)
    if fd is None or "variant_ops" not in fd.meta:
        return
    n = model.dof
    print("\nforward dynamics algorithms (the cheaper one is emitted as forward_dynamics)")
    for variant, c in fd.meta["variant_ops"].items():
        label = {"aba": "articulated-body (O(n), UDU^T)", "ldlt": "CRBA + RNEA + LDL^T"}.get(variant, variant)
        mark = "  <- emitted" if variant == fd.meta["variant"] else ""
        print(f"  {label:<32} {c.mul:>5} mul {c.add:>5} add {c.div:>3} div{mark}")
    print(f"  {'ReDySim, seed 000 Table 9.6':<32} {135 * n - 116:>5} mul {131 * n - 123:>5} add  (135n-116, 131n-123; n=6: 694/663)")


def cmd_convert(args) -> int:
    from .robot.convert import model_to_dh, model_to_urdf

    model = _load(args)
    text = model_to_urdf(model) if args.to == "urdf" else model_to_dh(model)
    if args.out:
        Path(args.out).write_text(text, encoding="utf-8", newline="\n")
        if not args.quiet:
            print(f"wrote {args.out}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Warnings as one line: ``eomgen: warning: ...``."""
    print(f"eomgen: warning: {message}", file=sys.stderr)


def build_parser() -> argparse.ArgumentParser:
    from .emit import TARGETS

    parser = argparse.ArgumentParser(prog="eomgen", description="Symbolic equations of motion and code for robot manipulators.")
    parser.add_argument("--version", action="version", version=f"eomgen {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    def robot_command(name, help_text):
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument("robot", help="robot description file (DH table in YAML, or URDF)")
        p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
        p.add_argument("--base", metavar="LINK", help="URDF: first (fixed) link of the chain (default: the root link)")
        p.add_argument("--tip", metavar="LINK", help="URDF: last link; its frame is the end-effector frame (default: the unique leaf)")
        p.add_argument("--gravity", metavar="X,Y,Z", help="gravity in base coordinates, e.g. 0,0,-9.81 (URDF default; "
                       "overrides a DH file's gravity); write --gravity=-9.81,0,0 when it starts with a minus")
        return p

    g = robot_command("generate", "Derive the equations of motion and write code for a target.")
    g.add_argument("--target", required=True, choices=sorted(TARGETS), help="code to emit")
    g.add_argument("--out", required=True, help="output directory (created if missing)")
    g.add_argument("--numeric", action="store_true", help="bake the parameter defaults into the code")
    g.add_argument("--real", choices=("double", "float"), default="double", help="floating-point type (C target)")
    g.add_argument("--trig", choices=("poly", "libm"), default="poly",
                   help="C target: sin/cos of all joint angles in one vectorisable polynomial loop (poly, default; "
                        "libm beyond |q| >= 1e5) or one <math.h> call each (libm)")
    g.set_defaults(func=cmd_generate)

    c = robot_command("check", "Cross-check every derivation path against the numeric reference.")
    c.add_argument("--samples", type=int, default=5, help="random states (default 5)")
    c.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    c.add_argument("--against", choices=("pinocchio",), help="compare the generated code with Pinocchio (optional package 'pin')")
    c.set_defaults(func=cmd_check)

    v = robot_command("convert", "Write the robot in another description format (DH YAML -> URDF, URDF -> DH YAML).")
    v.add_argument("--to", required=True, choices=("urdf", "dh"), help="output format")
    v.add_argument("--out", help="output file (default: standard output)")
    v.set_defaults(func=cmd_convert)

    i = robot_command("info", "Print DOF, joints, parameters and the operation count of each function.")
    i.add_argument("--numeric", action="store_true", help="count with the parameter defaults baked in")
    i.add_argument("--no-sizes", action="store_true", help="skip the Cortex-M4F text sizes of the C target")
    i.set_defaults(func=cmd_info)

    tq = robot_command("torques", "Joint torques (inverse dynamics) along a prescribed joint trajectory.")
    tq.add_argument("--trajectory", choices=("cycloidal",), default="cycloidal", help="seed 000 eq. 9.36/9.37 (default)")
    tq.add_argument("--q0", required=True, type=_vector_arg, help="initial joint values, comma-separated [rad | m]")
    tq.add_argument("--qT", required=True, type=_vector_arg, help="final joint values, comma-separated [rad | m]")
    tq.add_argument("--T", type=float, default=10.0, help="duration [s] (default 10)")
    tq.add_argument("--dt", type=float, default=0.01, help="sample step [s] (default 0.01)")
    tq.add_argument("--csv", help="write t,q1..qn,qd1..qdn,qdd1..qddn,tau1..taun")
    tq.add_argument("--plot", help="write a PNG, one panel per joint (needs matplotlib)")
    tq.set_defaults(func=cmd_torques)

    sm = robot_command("simulate", "Integrate the forward dynamics from an initial state.")
    sm.add_argument("--q0", required=True, type=_vector_arg, help="initial joint positions, comma-separated [rad | m]")
    sm.add_argument("--qd0", type=_vector_arg, help="initial joint velocities, comma-separated (default 0)")
    sm.add_argument("--T", type=float, default=5.0, help="duration [s] (default 5)")
    sm.add_argument("--dt", type=float, default=0.01, help="output (and RK4) step [s] (default 0.01)")
    sm.add_argument("--torque", default="zero", help="zero (default) or a CSV file t,tau1..taun (linear interpolation)")
    sm.add_argument("--integrator", choices=("rk4", "rk45"), default="rk45", help="fixed-step RK4 or adaptive Dormand-Prince RK45 (default)")
    sm.add_argument("--rtol", type=float, default=1e-8, help="rk45 relative tolerance (default 1e-8)")
    sm.add_argument("--atol", type=float, default=1e-10, help="rk45 absolute tolerance (default 1e-10)")
    sm.add_argument("--csv", help="write t,q1..qn,qd1..qdn")
    sm.add_argument("--plot", help="write a PNG, one panel per joint (needs matplotlib)")
    sm.set_defaults(func=cmd_simulate)

    rg = sub.add_parser("regenerate", help="Rewrite generated/ (C and NumPy code of every robots/*.yaml).",
                        description="Rewrite generated/ (C and NumPy code of every robots/*.yaml); removes stale files.")
    rg.add_argument("out", nargs="?", default="generated", help="output directory (default generated)")
    rg.add_argument("--robots", default="robots", help="directory of robot files (default robots)")
    rg.set_defaults(func=cmd_regenerate)

    from .bench.run import add_arguments as bench_arguments, cmd_bench

    bh = sub.add_parser("bench", help="Benchmark generated code and generation against Pinocchio, adam, NumPy.",
                        description="Benchmark generated code and generation against Pinocchio, adam, NumPy.")
    bench_arguments(bh)
    bh.set_defaults(func=cmd_bench)
    return parser


def cmd_regenerate(args) -> int:
    from .regenerate import regenerate

    changed = regenerate(args.out, args.robots)
    for rel in changed:
        print(f"updated {Path(args.out) / rel}")
    print(f"{len(changed)} file(s) changed")
    return 0


def _vector_arg(text):
    """A comma-separated vector; entries may be expressions such as -pi/2 (use --q0=-1.5,... for a leading minus)."""
    from .errors import ExpressionError
    from .robot.expressions import parse_expression

    try:
        return [float(parse_expression(item.strip(), {})) for item in text.split(",")]
    except (ExpressionError, TypeError, ValueError) as exc:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers such as 0,-1.57,0.635, got {text!r} ({exc})")


def cmd_torques(args) -> int:
    from .plotting import plot_joints
    from .simulate import write_csv
    from .trajectory import torque_profile

    progress = Progress(args.quiet)
    model = _load(args)
    progress(f"loaded {model.name}: {model.dof} DOF")
    t, q, qd, qdd, tau = torque_profile(model, args.q0, args.qT, args.T, args.dt)
    progress(f"inverse dynamics at {len(t)} samples")
    n = model.dof
    names = ["t"] + [f"{k}{i + 1}" for k in ("q", "qd", "qdd", "tau") for i in range(n)]
    if args.csv:
        write_csv(args.csv, names, [t, q, qd, qdd, tau])
        progress(f"wrote {args.csv}")
    if args.plot:
        prismatic = [b.joint.type == "prismatic" for b in model.bodies]
        plot_joints(args.plot, t, {"tau": tau}, prismatic, f"{model.name}: joint torques/forces, cycloidal trajectory (T = {args.T:g} s)")
        progress(f"wrote {args.plot}")
    print(f"eomgen torques {model.name}: {len(t)} samples, t = 0..{args.T:g} s")
    for i in range(n):
        unit = "N" if model.bodies[i].joint.type == "prismatic" else "N m"
        print(f"  tau{i + 1}: min {tau[:, i].min():12.6g}  max {tau[:, i].max():12.6g}  [{unit}]")
    return 0


def cmd_simulate(args) -> int:
    from .plotting import plot_joints
    from .simulate import load_torque_file, simulate, write_csv

    progress = Progress(args.quiet)
    model = _load(args)
    n = model.dof
    progress(f"loaded {model.name}: {n} DOF")
    torque = None if args.torque == "zero" else load_torque_file(args.torque, n)
    qd0 = args.qd0 if args.qd0 is not None else [0.0] * n
    sim = simulate(model, args.q0, qd0, args.T, args.dt, torque, args.integrator, args.rtol, args.atol)
    progress(f"{args.integrator}: {sim.steps} steps, {sim.rejected} rejected, {sim.evaluations} evaluations")
    if args.csv:
        names = ["t"] + [f"{k}{i + 1}" for k in ("q", "qd") for i in range(n)]
        write_csv(args.csv, names, [sim.t, sim.q, sim.qd])
        progress(f"wrote {args.csv}")
    if args.plot:
        prismatic = [b.joint.type == "prismatic" for b in model.bodies]
        plot_joints(args.plot, sim.t, {"q": sim.q}, prismatic, f"{model.name}: simulation ({args.integrator}, torque {args.torque})")
        progress(f"wrote {args.plot}")
    print(f"eomgen simulate {model.name}: {args.integrator}, {len(sim.t)} samples, t = 0..{args.T:g} s")
    print("  final q  " + ", ".join(f"{v:.6g}" for v in sim.q[-1]))
    if sim.energy is not None:
        abs_drift, rel_drift = sim.energy_drift()
        if any(b.joint.drive.viscous != 0 or b.joint.drive.coulomb != 0 for b in model.bodies):
            E = sim.energy[:, 0]
            print(f"  energy E(0) - E(T) = {E[0] - E[-1]:.6g} J dissipated by joint friction (not an integration error)")
        else:
            print(f"  energy drift max|E(t) - E(0)| = {abs_drift:.3e} J ({rel_drift:.3e} of the largest kinetic energy)")
    return 0


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    import warnings

    warnings.showwarning = _show_warning
    try:
        return args.func(args)
    except EomgenError as exc:
        print(f"eomgen: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("eomgen: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
