"""Velocities and accelerations from sampled positions: zero-phase low-pass filter, then central differences.

Measured logs hold positions (encoders) and torques, not accelerations. The positions are low-pass filtered
forwards and backwards (``scipy.signal.filtfilt`` with a Butterworth filter: no phase lag, so q̇ and q̈ stay
aligned with τ), then differentiated by second-order central differences (``numpy.gradient``). The torques
go through the same filter, so the model and the measurement see the same frequency content (the
"parallel filtering" of Gautier, "Dynamic identification of robots with power model", ICRA 1997). The
samples must be equally spaced.
"""

from __future__ import annotations

import numpy as np

from ..errors import EomgenError
from .optional import require

ORDER = 4
"""Butterworth filter order (doubled by the forward-backward pass)."""


EDGE_PERIODS = 3
"""Cut-off periods 1/f_c dropped at each end (where the filter's start-up transient and the one-sided
differences sit)."""


def differentiate(t, q, tau, cutoff: float | None = None):
    """(t, q, q̇, q̈, τ) filtered and differentiated, :data:`EDGE_PERIODS` cut-off periods dropped at each end; ``cutoff`` in Hz
    (default: a tenth of the sampling rate)."""
    signal = require("scipy.signal", "--differentiate")
    t = np.asarray(t, dtype=float)
    dt = np.diff(t)
    if len(t) < 3 or np.any(dt <= 0):
        raise EomgenError("--differentiate: expected at least 3 samples at strictly increasing times")
    h = float(np.mean(dt))
    if np.max(np.abs(dt - h)) > 1e-6 * h + 1e-12:
        raise EomgenError(f"--differentiate: expected equally spaced samples (steps from {dt.min():.6g} to {dt.max():.6g} s)")
    nyquist = 0.5 / h
    cutoff = 0.1 / h if cutoff is None else float(cutoff)
    if not 0 < cutoff < nyquist:
        raise EomgenError(f"--cutoff: expected a frequency between 0 and the Nyquist frequency {nyquist:.6g} Hz, got {cutoff:g}")
    b, a = signal.butter(ORDER, cutoff / nyquist)
    pad = 3 * max(len(a), len(b))
    if len(t) <= pad:
        raise EomgenError(f"--differentiate: expected more than {pad} samples for the filter, got {len(t)}")
    qf = signal.filtfilt(b, a, np.asarray(q, float), axis=0)
    tauf = signal.filtfilt(b, a, np.asarray(tau, float), axis=0)
    qd = np.gradient(qf, h, axis=0, edge_order=2)
    qdd = np.gradient(qd, h, axis=0, edge_order=2)
    k = int(np.ceil(EDGE_PERIODS / (cutoff * h)))
    if len(t) <= 4 * k:
        raise EomgenError(f"--differentiate: expected more than {4 * k} samples ({4 * EDGE_PERIODS} periods of the "
                          f"{cutoff:g} Hz cut-off), got {len(t)}")
    keep = slice(k, len(t) - k)
    return t[keep], qf[keep], qd[keep], qdd[keep], tauf[keep]
