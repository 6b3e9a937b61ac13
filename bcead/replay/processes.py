"""Random streams and the stochastic processes every replay model is built from.

Randomness
----------
All randomness of a replay derives from ONE integer seed. Each physical process draws from its own
child stream, ``numpy.random.SeedSequence(seed, spawn_key=(crc32(name), *keys))``: the mechanism of
``SeedSequence.spawn`` (children differ only by their ``spawn_key``), keyed by a stable process
name instead of a spawn counter, so adding, removing or reordering a process never changes the
draws of the others. Per-satellite streams add the PRN to the key, so the sky of one satellite does
not depend on which other satellites are in view.

Processes
---------
:func:`gauss_markov` is the first-order Gauss-Markov (exponentially correlated) process, exactly
discretised on a uniform grid (Brown & Hwang, *Introduction to Random Signals and Applied Kalman
Filtering*, 4th ed., 2012, sec. 2.9): ``x[k+1] = a x[k] + sqrt(1 - a^2) w[k]`` with
``a = exp(-step / corr)``, unit stationary variance. It serves both time (s) and travelled distance
(m) as the coordinate. :func:`smooth_gauss_markov` is the second-order (critically damped)
Gauss-Markov process, autocorrelation ``exp(-|lag|/corr) (1 + |lag|/corr)`` (same book, sec. 2.9
and its problems on the second-order process): its paths are differentiable, as a physical
medium's are (the ionosphere has no random-walk roughness at second scales), implemented as two
identical first-order stages started in their joint stationary state. :func:`sample_grid`
reads such a field at arbitrary coordinates by linear interpolation.
"""

from __future__ import annotations

import zlib

import numpy as np


def stream(seed: int, name: str, *keys: int) -> np.random.Generator:
    """The generator of one named process (and optional integer keys, e.g. a PRN).

    Parameters
    ----------
    seed : int
        The replay's seed (non-negative).
    name : str
        Stable process name, e.g. ``"code-thermal"``.
    *keys : int
        Further non-negative integers (satellite number, variant code, ...).

    Examples
    --------
    >>> a = stream(7, "clock").normal(size=3)
    >>> b = stream(7, "clock").normal(size=3)
    >>> bool((a == b).all())
    True
    """
    key = (zlib.crc32(name.encode("utf-8")), *(int(k) for k in keys))
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=key))


def gauss_markov(rng: np.random.Generator, n: int, step: float, corr: float,
                 columns: int | None = None) -> np.ndarray:
    """Unit-variance first-order Gauss-Markov samples on a uniform grid, started stationary.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of the white driving noise.
    n : int
        Number of grid points.
    step : float
        Grid spacing (s or m).
    corr : float
        Correlation time or length, same unit as ``step``; ``inf`` gives a random constant.
    columns : int, optional
        Number of independent columns; the result is then ``(n, columns)``.

    Returns
    -------
    numpy.ndarray
        ``(n,)`` or ``(n, columns)`` samples with unit variance and correlation ``exp(-lag/corr)``.
    """
    shape = (n,) if columns is None else (n, columns)
    white = rng.standard_normal(shape)
    if n == 0:
        return white
    a = 0.0 if corr <= 0 else float(np.exp(-step / corr)) if np.isfinite(corr) else 1.0
    if a == 0.0:
        return white
    if a == 1.0:
        return np.broadcast_to(white[:1], shape).copy()
    b = np.sqrt(1.0 - a * a)
    drive = white * b
    drive[0] = white[0]  # stationary start: x[0] ~ N(0, 1)
    from scipy.signal import lfilter  # here: scipy.signal takes a second to import

    return lfilter([1.0], [1.0, -a], drive, axis=0)


def smooth_gauss_markov(rng: np.random.Generator, n: int, step: float, corr: float,
                        columns: int | None = None) -> np.ndarray:
    """Unit-variance second-order Gauss-Markov samples on a uniform grid, started stationary.

    Two cascaded first-order stages ``x[k] = a x[k-1] + b w[k]``, ``y[k] = a y[k-1] + b x[k]``
    (``a = exp(-step / corr)``, ``b = sqrt(1 - a^2)``), the output scaled by
    ``sqrt((1 - a^2) / (1 + a^2))`` to unit variance; ``(x[0], y[0])`` is drawn from their joint
    stationary distribution. Autocorrelation ``exp(-lag/corr) (1 + lag/corr)`` in the limit of a
    fine grid.

    Parameters
    ----------
    rng : numpy.random.Generator
    n : int
        Number of grid points.
    step, corr : float
        Grid spacing and correlation time (or length), same unit; ``corr > 0`` and finite.
    columns : int, optional
        Number of independent columns; the result is then ``(n, columns)``.
    """
    shape = (n,) if columns is None else (n, columns)
    if n == 0:
        return np.zeros(shape)
    a = float(np.exp(-step / corr))
    b = np.sqrt(1.0 - a * a)
    var_y = (1.0 + a * a) / (1.0 - a * a)
    cov_xy = b / (1.0 - a * a)
    first = rng.standard_normal((2, *shape[1:]))
    x0 = first[0]
    y0 = cov_xy * x0 + np.sqrt(max(var_y - cov_xy**2, 0.0)) * first[1]
    white = rng.standard_normal(shape)
    drive = b * white
    drive[0] = x0
    from scipy.signal import lfilter  # here: scipy.signal takes a second to import

    x = lfilter([1.0], [1.0, -a], drive, axis=0)
    zi = np.reshape(a * y0, (1, *shape[1:]))
    y = np.empty(shape)
    y[0] = y0
    y[1:] = lfilter([b], [1.0, -a], x[1:], axis=0, zi=zi)[0]
    return y / np.sqrt(var_y)


def sample_grid(field: np.ndarray, step: float, coord: np.ndarray,
                column: np.ndarray | None = None) -> np.ndarray:
    """Linear interpolation of a gridded field at coordinates (clamped to the grid's ends).

    Parameters
    ----------
    field : numpy.ndarray
        ``(n,)`` or ``(n, m)`` values on the grid ``0, step, 2 step, ...``.
    step : float
        Grid spacing.
    coord : numpy.ndarray
        Coordinates to read, same unit as ``step``.
    column : numpy.ndarray of int, optional
        Column of ``field`` for each coordinate (required when ``field`` is 2-D).
    """
    pos = np.clip(np.asarray(coord, float) / step, 0.0, field.shape[0] - 1.0)
    lo = np.minimum(np.floor(pos).astype(np.int64), field.shape[0] - 1)
    hi = np.minimum(lo + 1, field.shape[0] - 1)
    w = pos - lo
    if field.ndim == 1:
        return field[lo] * (1.0 - w) + field[hi] * w
    return field[lo, column] * (1.0 - w) + field[hi, column] * w


def run_length(flag: np.ndarray) -> np.ndarray:
    """Length of the run of True ending at each element, along axis 0 (0 where False).

    Examples
    --------
    >>> run_length(np.array([True, True, False, True])).tolist()
    [1, 2, 0, 1]
    """
    flag = np.asarray(flag, bool)
    idx = np.arange(flag.shape[0]).reshape((-1,) + (1,) * (flag.ndim - 1))
    idx = np.broadcast_to(idx, flag.shape)
    last_false = np.where(flag, -1, idx)
    last_false = np.maximum.accumulate(last_false, axis=0)
    return np.where(flag, idx - last_false, 0)


def forward_fill_state(event: np.ndarray, initial: int = 0) -> np.ndarray:
    """Carry the last non-zero event value forward along axis 0 (``initial`` before the first).

    Examples
    --------
    >>> forward_fill_state(np.array([0, 1, 0, -1, 0]), initial=-1).tolist()
    [-1, 1, 1, -1, -1]
    """
    event = np.asarray(event)
    idx = np.arange(event.shape[0]).reshape((-1,) + (1,) * (event.ndim - 1))
    idx = np.broadcast_to(idx, event.shape)
    pos = np.where(event != 0, idx, -1)
    pos = np.maximum.accumulate(pos, axis=0)
    taken = np.take_along_axis(event, np.maximum(pos, 0), axis=0)
    return np.where(pos >= 0, taken, initial)


def group_start_index(new: np.ndarray) -> np.ndarray:
    """Index of the first row of each row's group (groups start where ``new`` is True)."""
    new = np.asarray(new, bool).copy()
    if len(new):
        new[0] = True
    return np.maximum.accumulate(np.where(new, np.arange(len(new)), 0))


def group_cumsum(values: np.ndarray, new: np.ndarray) -> np.ndarray:
    """Cumulative sum restarting where ``new`` is True (rows in group order).

    Examples
    --------
    >>> group_cumsum(np.array([1, 2, 3, 4]), np.array([True, False, True, False])).tolist()
    [1, 3, 3, 7]
    """
    values = np.asarray(values)
    total = np.cumsum(values)
    start = group_start_index(new)
    return total - total[start] + values[start]
