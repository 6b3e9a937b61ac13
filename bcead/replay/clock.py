"""Receiver clock: bias and drift of a temperature-compensated crystal oscillator (TCXO).

Two-state model (phase ``b`` in s, frequency ``d`` in s/s) driven by white frequency noise and
random-walk frequency noise, discretised exactly over a step ``dt`` (Brown & Hwang, *Introduction
to Random Signals and Applied Kalman Filtering*, 4th ed., 2012, sec. 9.3)::

    S_f = h0 / 2,   S_g = 2 pi^2 h_-2
    Q   = [[S_f dt + S_g dt^3 / 3, S_g dt^2 / 2],
           [S_g dt^2 / 2,          S_g dt       ]]

with the power-law (Allan variance) coefficients of a typical TCXO from the same table:
``h0 = 2e-19 s``, ``h_-2 = 2e-20 1/s`` (flicker ``h_-1 = 7e-21`` is not modelled). The initial
frequency offset is drawn from N(0, (0.3 ppm)^2), within a TCXO's +-0.5..2 ppm specification, and
the initial bias from N(0, (1 us)^2) (a software receiver sets its time from its first fix).

Optional millisecond clock jumps (``jumps=True``): whenever |bias| exceeds 1 ms the receiver steps
its clock by one millisecond, as many receivers do to keep the bias within +-1 ms; code and phase
both see the step. Off by default: at 0.3 ppm a 30-minute drive stays well inside 1 ms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ClockModel:
    """Power-law noise coefficients and initial-state spreads of the receiver oscillator."""

    h0: float = 2e-19
    """White-frequency coefficient, s (Brown & Hwang Table 9.1, TCXO)."""
    h_2: float = 2e-20
    """Random-walk-frequency coefficient, 1/s (Brown & Hwang Table 9.1, TCXO)."""
    drift_sigma: float = 0.3e-6
    """Standard deviation of the initial frequency offset, s/s."""
    bias_sigma: float = 1e-6
    """Standard deviation of the initial bias, s."""
    jumps: bool = False
    """Apply 1-ms clock steps when |bias| > 1 ms."""


def simulate_clock(rng: np.random.Generator, n: int, dt: float,
                   model: ClockModel = ClockModel()) -> tuple[np.ndarray, np.ndarray]:
    """Bias (s) and drift (s/s) of the receiver clock on a uniform grid.

    Parameters
    ----------
    rng : numpy.random.Generator
        The clock's own random stream.
    n : int
        Number of grid points.
    dt : float
        Grid spacing, s.
    model : ClockModel
        Oscillator parameters.

    Returns
    -------
    bias, drift : numpy.ndarray
        ``(n,)`` each; bias in s, drift in s/s.
    """
    sf, sg = model.h0 / 2.0, 2.0 * np.pi**2 * model.h_2
    q = np.array([[sf * dt + sg * dt**3 / 3.0, sg * dt**2 / 2.0],
                  [sg * dt**2 / 2.0, sg * dt]])
    chol = np.linalg.cholesky(q)
    w = rng.standard_normal((n, 2)) @ chol.T
    d0 = rng.normal(0.0, model.drift_sigma)
    b0 = rng.normal(0.0, model.bias_sigma)
    drift = d0 + np.cumsum(np.r_[0.0, w[1:, 1]]) if n else np.zeros(0)
    # b[k+1] = b[k] + d[k] dt + w_b[k]: a discrete integral of the drift plus the phase noise
    steps = np.r_[0.0, drift[:-1] * dt + w[1:, 0]] if n else np.zeros(0)
    from scipy.signal import lfilter  # here: scipy.signal takes a second to import

    bias = b0 + lfilter([1.0], [1.0, -1.0], steps)
    if model.jumps:
        bias = bias - 1e-3 * np.trunc(bias / 1e-3)
    return bias, drift
