"""Plots of joint time histories (matplotlib, the optional `plot` extra: ``pip install -e ".[plot]"``).

One panel per joint, shared time axis, every axis labelled with its quantity and the unit its joint
gives (``joint.units``: rad or m for positions, N m or N for torques/forces). Files are written with the
non-interactive Agg backend, so no display is needed.
"""

from __future__ import annotations

from .errors import EomgenError
from .robot.joints import Units

UNIT_FIELD = {"q": "position", "qd": "velocity", "qdd": "acceleration", "tau": "effort", "e": "position"}
SYMBOLS = {"q": r"q", "qd": r"\dot q", "qdd": r"\ddot q", "tau": r"\tau", "e": r"e"}  # matplotlib mathtext


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise EomgenError("plotting needs matplotlib, which is not installed; install it with: pip install matplotlib "
                          "(or, in the eomgen source folder, pip install -e '.[plot]')") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def axis_label(kind: str, joint: int, units: Units) -> str:
    unit = getattr(units, UNIT_FIELD[kind]).replace("^2", "$^2$")  # mathtext superscript
    return f"${SYMBOLS[kind]}_{{{joint + 1}}}$ [{unit}]"


def plot_joints(path, t, series, units, title=""):
    """Write a PNG with one panel per joint (see :func:`figure_joints`) through :mod:`eomgen.writer`."""
    _save(path, figure_joints(t, series, units, title))


def _save(path, fig):
    import io

    from .writer import write_file

    plt = _pyplot()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    write_file(path, buffer.getvalue())
    plt.close(fig)


def figure_joints(t, series, units, title=""):
    """One row of panels per joint, one column per kind; ``series``: {kind: (N, n) array}, kind in q, qd,
    qdd, tau, e; ``units``: per joint, its :class:`~eomgen.robot.joints.Units` (``joint.units``)."""
    return figure_overlay(t, {"": series}, units, title)


def figure_overlay(t, runs, units, title=""):
    """:func:`figure_joints` with several runs overlaid: ``runs`` is {label: {kind: (N, n) array}} (one
    legend entry per non-empty label, on the first panel)."""
    plt = _pyplot()
    kinds = list(next(iter(runs.values())))
    n = len(units)
    fig, axes = plt.subplots(n, len(kinds), sharex=True, figsize=(4.2 * len(kinds) + 1.5, 1.7 * n + 1.0), squeeze=False)
    for c, kind in enumerate(kinds):
        for j in range(n):
            ax = axes[j][c]
            for label, series in runs.items():
                ax.plot(t, series[kind][:, j], lw=1.4 if len(runs) == 1 else 1.1, label=label or None)
            ax.set_ylabel(axis_label(kind, j, units[j]))
            ax.grid(True, alpha=0.3)
        axes[-1][c].set_xlabel("time t [s]")
    if any(runs):
        axes[0][0].legend(fontsize="small")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_overlay(path, t, runs, units, title=""):
    """Write a PNG of :func:`figure_overlay` through :mod:`eomgen.writer`."""
    _save(path, figure_overlay(t, runs, units, title))


def plot_trajectory(path, t, q, qd, qdd, units, title=""):
    """Positions, velocities and accelerations: one row per joint, one column per derivative."""
    plot_joints(path, t, {"q": q, "qd": qd, "qdd": qdd}, units, title)
