"""``eomgen bench``: generated code and generation speed, measured side by side with Pinocchio, adam and
the numeric reference (see docs/benchmarks.md)."""

from .run import Config, add_arguments, cmd_bench, main, run

__all__ = ["Config", "add_arguments", "cmd_bench", "main", "run"]
