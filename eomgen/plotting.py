"""Plots of joint time histories (matplotlib, an optional extra: ``pip install eomgen[plot]``).

One panel per joint, shared time axis, every axis labelled with its quantity and unit (rad or m for
positions, N m or N for torques/forces depending on the joint type). Files are written with the
non-interactive Agg backend, so no display is needed.
"""

from __future__ import annotations

from .errors import EomgenError

UNITS = {
    "q": ("rad", "m"),
    "qd": ("rad/s", "m/s"),
    "qdd": ("rad/s$^2$", "m/s$^2$"),
    "tau": ("N m", "N"),
}
SYMBOLS = {"q": r"q", "qd": r"\dot q", "qdd": r"\ddot q", "tau": r"\tau"}  # matplotlib mathtext


def _pyplot():
    try:
        import matplotlib
    except ImportError:
        raise EomgenError("plotting needs matplotlib, which is not installed; install it with: pip install eomgen[plot]") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def axis_label(kind: str, joint: int, prismatic: bool) -> str:
    unit = UNITS[kind][1 if prismatic else 0]
    return f"${SYMBOLS[kind]}_{{{joint + 1}}}$ [{unit}]"


def plot_joints(path, t, series, prismatic, title=""):
    """Write a PNG with one panel per joint (see :func:`figure_joints`)."""
    plt = _pyplot()
    fig = figure_joints(t, series, prismatic, title)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def figure_joints(t, series, prismatic, title=""):
    """One row of panels per joint, one column per kind; ``series``: {kind: (N, n) array}, kind in q, qd,
    qdd, tau; ``prismatic``: per joint, whether its unit is m (N) rather than rad (N m)."""
    plt = _pyplot()
    kinds = list(series)
    n = len(prismatic)
    fig, axes = plt.subplots(n, len(kinds), sharex=True, figsize=(4.2 * len(kinds) + 1.5, 1.7 * n + 1.0), squeeze=False)
    for c, kind in enumerate(kinds):
        data = series[kind]
        for j in range(n):
            ax = axes[j][c]
            ax.plot(t, data[:, j], lw=1.4)
            ax.set_ylabel(axis_label(kind, j, prismatic[j]))
            ax.grid(True, alpha=0.3)
        axes[-1][c].set_xlabel("time t [s]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_trajectory(path, t, q, qd, qdd, prismatic, title=""):
    """Positions, velocities and accelerations: one row per joint, one column per derivative."""
    plot_joints(path, t, {"q": q, "qd": qd, "qdd": qdd}, prismatic, title)
