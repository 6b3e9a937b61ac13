"""Single point positioning: epoch-by-epoch weighted least squares, vectorised over epochs.

Unknowns per epoch: ECEF position, the receiver clock of the first system (m) and one
inter-system offset per further system. Gauss-Newton from the a-priori position (or the Earth's
centre), at most ``max_iterations`` steps, stopping per epoch when the step is under
``tolerance_m``. The weighting and the validation follow RTKLIB's ``pntpos`` defaults, so the
results can be compared with RTKLIB's single-point solutions:

- code variance ``a^2 + b^2 / sin(el)`` with ``a = b = 0.3 m`` (RTKLIB ``err = 100 x 0.003``),
  plus code-bias ``0.3^2``, ephemeris ``2.4^2`` (the URA of a 2-m broadcast accuracy class),
  Klobuchar ``(0.5 I)^2`` and Saastamoinen ``(0.3 / (sin(el) + 0.1))^2`` model variances;
- elevation mask applied once the position is known (the first step from the Earth's centre
  uses every satellite with equal weights);
- a solution is rejected by a chi-square test of the weighted residuals (alpha = 0.001) and
  when GDOP exceeds 30; an optional screening removes the worst residual above
  ``outlier_sigma`` and re-solves, at most ``max_outliers`` times per epoch.

A source-given code variance (the table's ``pr_variance``, e.g. smartLoc) replaces the
elevation model for that row. A combined code (the ionosphere-free combination, table attribute
``code_noise_factor``) scales the ``a, b`` part by that factor, as RTKLIB does (by 3) for IFLC.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pandas as pd

from bcead.constants import C_LIGHT
from bcead.model.geometry import Terms, sagnac_rotate
from bcead.model.settings import SppSettings
from bcead.obs import code_correction
from bcead.quantiles import chi2_ppf

__all__ = ["SppResult", "SppSettings", "Terms", "code_variance", "model_variance", "scaled_noise",
           "solve_epochs", "solve_spp"]

EARTH_SURFACE_M = (6.0e6, 7.0e6)
"""Geocentric distances accepted as a known position (elevations and delays computable)."""


class TermModel(Protocol):
    def __call__(self, rx_rows: np.ndarray, known: np.ndarray) -> Terms: ...


@dataclass(frozen=True)
class SppResult:
    """Per epoch: ``position (E,3)``, ``clock (E,)`` m, ``offsets (E,m)`` m (first column 0),
    ``converged``, ``valid`` (converged and passing the checks), ``n_used``, ``gdop``, ``chi2``;
    per row: ``residual`` m and ``used``."""

    position: np.ndarray
    clock: np.ndarray
    offsets: np.ndarray
    converged: np.ndarray
    valid: np.ndarray
    n_used: np.ndarray
    gdop: np.ndarray
    chi2: np.ndarray
    residual: np.ndarray
    used: np.ndarray


def solve_epochs(epoch: np.ndarray, system: np.ndarray, pseudorange: np.ndarray,
                 model: TermModel, x0: np.ndarray, *, source_variance: np.ndarray | None = None,
                 settings: SppSettings | None = None, use: np.ndarray | None = None,
                 noise_factor: float = 1.0) -> SppResult:
    """Solve every epoch at once.

    Parameters
    ----------
    epoch : int array (n,)
        Epoch index 0..E-1 of each row, non-decreasing.
    system : int array (n,)
        System column 0..m-1 of each row (0 = the clock reference system).
    pseudorange : array (n,)
        Code with the satellite clock and biases already removed, m.
    model : callable
        ``model(rx_rows, known) -> Terms``.
    x0 : array (E, 3)
        Starting positions, m.
    source_variance : array (n,), optional
        Code variances given by the source, m^2 (NaN where none).
    settings : SppSettings, optional
    use : bool array (n,), optional
        Rows allowed in the solution.
    noise_factor : float, default=1.0
        Standard deviation of the code over one frequency's (the ionosphere-free combination's
        2.978, :data:`bcead.model.combination.NOISE_FACTOR`): scales the ``a^2 + b^2 / sin(el)``
        part of the variance, as RTKLIB's ``varerr`` does for IFLC (by 3).
    """
    s = settings or SppSettings()
    if noise_factor != 1.0:
        s = scaled_noise(s, noise_factor)
    n_epochs = len(x0)
    use = np.ones(len(epoch), bool) if use is None else use.copy()
    x = np.asarray(x0, dtype=float).copy()
    clk = np.zeros((n_epochs, int(system.max(initial=0)) + 1))
    for _ in range(1 + (s.max_outliers if s.outlier_sigma else 0)):
        x, clk, converged = _iterate(epoch, system, pseudorange, model, x, clk, s,
                                     source_variance, use)
        final = _evaluate(epoch, system, pseudorange, model, x, clk, s, source_variance, use)
        if not s.outlier_sigma or not _screen(final, epoch, use, s.outlier_sigma):
            break
    return _validate(final, converged, x, clk, epoch, s)


def _sin_elevation(elevation_deg: np.ndarray) -> np.ndarray:
    return np.sin(np.radians(np.clip(elevation_deg, 1e-3, 90.0)))


def scaled_noise(settings: SppSettings, noise_factor: float) -> SppSettings:
    """``settings`` with the receiver noise terms ``a``, ``b`` times ``noise_factor``."""
    return dataclasses.replace(settings, code_sigma_a_m=settings.code_sigma_a_m * noise_factor,
                               code_sigma_b_m=settings.code_sigma_b_m * noise_factor)


def code_variance(elevation_deg: np.ndarray, settings: SppSettings) -> np.ndarray:
    """RTKLIB pntpos code variance ``a^2 + b^2 / sin(el)`` + code bias + ephemeris, m^2."""
    s = settings
    return (s.code_sigma_a_m**2 + s.code_sigma_b_m**2 / _sin_elevation(elevation_deg)
            + s.code_bias_sigma_m**2 + s.ephemeris_sigma_m**2)


def model_variance(elevation_deg: np.ndarray, iono_m: np.ndarray, tropo_m: np.ndarray,
                   settings: SppSettings) -> np.ndarray:
    """Variance of the applied Klobuchar ``(f I)^2`` and troposphere ``(0.3 / (sin el + 0.1))^2``
    corrections (the latter only where one was applied), m^2."""
    tropo_var = np.where(tropo_m != 0.0,
                         (settings.tropo_sigma_m / (_sin_elevation(elevation_deg) + 0.1)) ** 2,
                         0.0)
    return (settings.iono_error_factor * iono_m) ** 2 + tropo_var


def _geometry_rows(epoch, system, pr, model, x, clk, s, source_variance, use):
    rx = x[epoch]
    norm = np.linalg.norm(x, axis=1)
    known = ((norm > EARTH_SURFACE_M[0]) & (norm < EARTH_SURFACE_M[1]))[epoch]
    terms = model(rx, known)
    los = terms.sat_pos - rx
    rng = np.linalg.norm(los, axis=1)
    unit = los / rng[:, None]
    offsets = np.where(system > 0, clk[epoch, system], 0.0)
    residual = pr - terms.delay - (rng + clk[epoch, 0] + offsets)
    el = np.where(known, terms.elevation, 90.0)
    variance = code_variance(el, s)
    if source_variance is not None:
        variance = np.where(np.isfinite(source_variance), source_variance, variance)
    variance = variance + np.where(known, terms.variance, 0.0)
    active = use & np.isfinite(residual) & (~known | (el >= s.elevation_mask_deg))
    return unit, residual, variance, active


def _normal_equations(epoch, system, unit, residual, variance, active, n_epochs, n_sys):
    n = len(epoch)
    p = 4 + n_sys - 1
    design = np.zeros((n, p))
    design[:, :3] = -unit
    design[:, 3] = 1.0
    extra = system > 0
    design[np.flatnonzero(extra), 3 + system[extra]] = 1.0
    w = np.where(active, 1.0 / variance, 0.0)
    v = np.where(active, residual, 0.0)
    starts = np.r_[0, np.flatnonzero(np.diff(epoch)) + 1]
    present_epochs = epoch[starts]
    normal = np.zeros((n_epochs, p, p))
    rhs = np.zeros((n_epochs, p))
    normal[present_epochs] = np.add.reduceat(w[:, None, None] * design[:, :, None]
                                             * design[:, None, :], starts, axis=0)
    rhs[present_epochs] = np.add.reduceat((w * v)[:, None] * design, starts, axis=0)
    counts = np.zeros((n_epochs, n_sys))
    onehot = (system[:, None] == np.arange(n_sys)) & active[:, None]
    counts[present_epochs] = np.add.reduceat(onehot.astype(float), starts, axis=0)
    return normal, rhs, counts, design


def _iterate(epoch, system, pr, model, x, clk, s, source_variance, use):
    n_epochs, n_sys = len(x), clk.shape[1]
    x, clk = x.copy(), clk.copy()
    converged = np.zeros(n_epochs, bool)
    for _ in range(s.max_iterations):
        unit, residual, variance, active = _geometry_rows(epoch, system, pr, model, x, clk, s,
                                                          source_variance, use)
        normal, rhs, counts, _ = _normal_equations(epoch, system, unit, residual, variance,
                                                   active, n_epochs, n_sys)
        absent = counts == 0
        idx = np.arange(n_sys)
        normal[:, 3 + idx, 3 + idx] += absent                  # pin unobserved clocks
        solvable = counts.sum(axis=1) >= 3 + (~absent).sum(axis=1)
        normal[~solvable] = np.eye(normal.shape[1])
        rhs[~solvable] = 0.0
        step = np.linalg.solve(normal, rhs[..., None])[..., 0]
        update = solvable & ~converged
        x[update] += step[update, :3]
        clk[update, 0] += step[update, 3]
        clk[update, 1:] += step[update, 4:]
        converged |= update & (np.linalg.norm(step, axis=1) < s.tolerance_m)
        if np.all(converged | ~solvable):
            break
    return x, clk, converged


@dataclass
class _Final:
    residual: np.ndarray
    variance: np.ndarray
    active: np.ndarray
    unit: np.ndarray
    counts: np.ndarray


def _evaluate(epoch, system, pr, model, x, clk, s, source_variance, use) -> _Final:
    unit, residual, variance, active = _geometry_rows(epoch, system, pr, model, x, clk, s,
                                                      source_variance, use)
    _, _, counts, _ = _normal_equations(epoch, system, unit, residual, variance, active,
                                        len(x), clk.shape[1])
    return _Final(residual, variance, active, unit, counts)


def _screen(final: _Final, epoch, use, threshold) -> bool:
    """Drop the worst row of each epoch whose largest normalised residual exceeds threshold."""
    score = np.where(final.active, np.abs(final.residual) / np.sqrt(final.variance), -1.0)
    dof = final.counts.sum(axis=1) - 3 - (final.counts > 0).sum(axis=1)
    frame = pd.DataFrame({"epoch": epoch, "score": score})
    worst = frame.groupby("epoch")["score"].idxmax()
    rows = worst.to_numpy()
    bad = (score[rows] > threshold) & (dof[worst.index.to_numpy()] >= 1)
    use[rows[bad]] = False
    return bool(bad.any())


def _validate(final: _Final, converged, x, clk, epoch, s: SppSettings) -> SppResult:
    n_epochs = len(x)
    starts = np.r_[0, np.flatnonzero(np.diff(epoch)) + 1]
    present = epoch[starts]
    weighted = np.where(final.active, final.residual**2 / final.variance, 0.0)
    vv = np.zeros(n_epochs)
    vv[present] = np.add.reduceat(weighted, starts)
    n_used = final.counts.sum(axis=1).astype(int)
    dof = n_used - 3 - (final.counts > 0).sum(axis=1)
    valid = converged & (dof >= 0)
    if s.chi2_alpha:
        limit = chi2_ppf(1.0 - s.chi2_alpha, np.maximum(dof, 1))
        valid &= ~((dof > 0) & (vv > limit))
    gdop = _gdop(final, epoch, starts, present, n_epochs)
    valid &= np.isfinite(gdop) & (gdop <= s.max_gdop)
    offsets = clk.copy()
    offsets[:, 0] = 0.0
    return SppResult(x, clk[:, 0].copy(), offsets, converged & (dof >= 0), valid, n_used, gdop,
                     vv, final.residual, final.active)


def _gdop(final: _Final, epoch, starts, present, n_epochs) -> np.ndarray:
    design = np.column_stack((-final.unit, np.ones(len(epoch))))
    w = final.active.astype(float)
    normal = np.zeros((n_epochs, 4, 4))
    normal[present] = np.add.reduceat(w[:, None, None] * design[:, :, None] * design[:, None, :],
                                      starts, axis=0)
    ok = np.linalg.matrix_rank(normal) == 4
    normal[~ok] = np.eye(4)
    gdop = np.sqrt(np.trace(np.linalg.inv(normal), axis1=1, axis2=2))
    return np.where(ok, gdop, np.inf)


class _TableTerms:
    """Terms from an observation table: corrections already applied, Sagnac refined."""

    def __init__(self, table: pd.DataFrame, settings: SppSettings):
        self.sat = table[["sat_x", "sat_y", "sat_z"]].to_numpy()
        self.rx_ap = table[["rx_x", "rx_y", "rx_z"]].to_numpy()
        self.range_ap = np.linalg.norm(self.sat - self.rx_ap, axis=1)
        self.elevation = table["elevation"].to_numpy()
        self.variance = model_variance(self.elevation, table["iono"].to_numpy(),
                                       table["tropo"].to_numpy(), settings)
        self.ap_known = np.linalg.norm(self.rx_ap, axis=1) > EARTH_SURFACE_M[0]

    def __call__(self, rx_rows: np.ndarray, known: np.ndarray) -> Terms:
        rng = np.linalg.norm(self.sat - rx_rows, axis=1)
        extra = np.where(self.ap_known & known, (rng - self.range_ap) / C_LIGHT, 0.0)
        sat = sagnac_rotate(self.sat, extra)
        return Terms(sat, self.elevation, np.zeros(len(rng)), self.variance)


def solve_spp(table: pd.DataFrame, settings: SppSettings | None = None, *,
              diagnostics: bool = False) -> pd.DataFrame:
    """Single point positions of every epoch of an observation table.

    Parameters
    ----------
    table : DataFrame
        A :mod:`bcead.obs` table (its corrections, elevations and a-priori positions are used).
    settings : SppSettings, optional
    diagnostics : bool, default=False
        Add ``epoch, n_used, gdop, chi2`` columns.

    Returns
    -------
    DataFrame
        ``week, tow, x, y, z, clock`` (m; clock of the first system in the table, in metres),
        one row per valid epoch.
    """
    settings = settings or SppSettings()
    epoch = table["epoch"].to_numpy()
    n_epochs = int(epoch.max()) + 1 if len(epoch) else 0
    systems = sorted(table["system"].unique(), key=lambda c: (c != "G", c))
    system = pd.Categorical(table["system"], categories=systems).codes.astype(np.int64)
    pr = table["pseudorange"].to_numpy() - code_correction(table)
    first = np.r_[0, np.flatnonzero(np.diff(epoch)) + 1] if len(epoch) else np.array([], int)
    x0 = np.zeros((n_epochs, 3))
    rx_ap = table[["rx_x", "rx_y", "rx_z"]].to_numpy()
    x0[epoch[first]] = rx_ap[first]
    columns = ["week", "tow", "x", "y", "z", "clock"]
    if n_epochs == 0:
        return pd.DataFrame({c: [] for c in columns})
    result = solve_epochs(epoch, system, pr, _TableTerms(table, settings), x0,
                          source_variance=table["pr_variance"].to_numpy(), settings=settings,
                          noise_factor=float(table.attrs.get("code_noise_factor", 1.0)))
    out = pd.DataFrame({"week": table["week"].to_numpy()[first],
                        "tow": table["tow"].to_numpy()[first],
                        "x": result.position[:, 0], "y": result.position[:, 1],
                        "z": result.position[:, 2], "clock": result.clock})
    if diagnostics:
        out["epoch"] = np.arange(n_epochs)
        out["n_used"] = result.n_used
        out["gdop"] = result.gdop
        out["chi2"] = result.chi2
    return out[result.valid].reset_index(drop=True)
