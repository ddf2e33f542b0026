"""The ``eomgen`` command line: generate, check, info.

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

    return load_robot(args.robot, **getattr(args, "robot_options", {}))


def cmd_generate(args) -> int:
    from .emit import Options, generate

    progress = Progress(args.quiet)
    model = _load(args)
    progress(f"loaded {model.name}: {model.dof} DOF, {len(model.parameters)} parameters")
    files = generate(model, args.target, Options(numeric=args.numeric, real=args.real), progress=progress)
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
    return 0


def build_parser() -> argparse.ArgumentParser:
    from .emit import TARGETS

    parser = argparse.ArgumentParser(prog="eomgen", description="Symbolic equations of motion and code for robot manipulators.")
    parser.add_argument("--version", action="version", version=f"eomgen {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    def robot_command(name, help_text):
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.add_argument("robot", help="robot description file (DH table in YAML)")
        p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
        return p

    g = robot_command("generate", "Derive the equations of motion and write code for a target.")
    g.add_argument("--target", required=True, choices=sorted(TARGETS), help="code to emit")
    g.add_argument("--out", required=True, help="output directory (created if missing)")
    g.add_argument("--numeric", action="store_true", help="bake the parameter defaults into the code")
    g.add_argument("--real", choices=("double", "float"), default="double", help="floating-point type (C target)")
    g.set_defaults(func=cmd_generate)

    c = robot_command("check", "Cross-check every derivation path against the numeric reference.")
    c.add_argument("--samples", type=int, default=5, help="random states (default 5)")
    c.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    c.set_defaults(func=cmd_check)

    i = robot_command("info", "Print DOF, joints, parameters and the operation count of each function.")
    i.add_argument("--numeric", action="store_true", help="count with the parameter defaults baked in")
    i.set_defaults(func=cmd_info)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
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
