"""Per-epoch errors of one run against its reference, and the run's summary.

``diff = ENU_reference - ENU_estimate`` about the first reference point (WGS-84); the horizontal
RSOS is ``sqrt(dE^2 + dN^2)`` and the spatial one ``sqrt(dE^2 + dN^2 + dU^2)``
([BCE] examples/make_plots/utils/get_stats.m). Times: continuous GPS seconds when the reference
carries a GPS week, else seconds of week (or the source's relative time stamps, e.g. smartLoc).
"""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd

from bcead.constants import SECONDS_PER_WEEK
from bcead.errors import InputError
from bcead.evaluate.enu import Origin, ecef_to_enu, origin_from_ecef
from bcead.evaluate.match import DEFAULT_TOLERANCE_S, match_times
from bcead.evaluate.stats import summarize
from bcead.io.truth import is_static, reference_at

__all__ = ["ERROR_COLUMNS", "MIN_MATCHED_SHARE", "epoch_errors", "evaluate_run"]

log = logging.getLogger(__name__)

MIN_MATCHED_SHARE = 0.9
"""A reference that matches fewer than this share of the estimate's epochs is warned about."""

ERROR_COLUMNS = ("week", "tow", "ref_tow", "dt", "ref_e", "ref_n", "ref_u", "est_e", "est_n",
                 "est_u", "de", "dn", "du", "horizontal", "spatial")
"""Columns of the per-epoch error table (times s, positions and errors m, ENU)."""


def epoch_seconds(frame: pd.DataFrame, *, use_week: bool) -> np.ndarray:
    """Time of each row, s: ``week * 604800 + tow`` if ``use_week``, else ``tow``."""
    tow = frame["tow"].to_numpy(float)
    if not use_week:
        return tow
    return frame["week"].to_numpy(float) * SECONDS_PER_WEEK + tow


def _time_bases(trajectory: pd.DataFrame, reference: pd.DataFrame,
                source: str | None) -> tuple[np.ndarray, np.ndarray]:
    use_week = "week" in reference.columns
    if not use_week and trajectory["week"].nunique() > 1:
        raise InputError(source, "the trajectory spans several GPS weeks but the reference has "
                                 "only seconds of week; give a reference with a week column")
    return (epoch_seconds(trajectory, use_week=use_week),
            epoch_seconds(reference, use_week=use_week))


def epoch_errors(trajectory: pd.DataFrame, reference: pd.DataFrame, *,
                 tolerance: float = DEFAULT_TOLERANCE_S,
                 source: str | None = None) -> tuple[pd.DataFrame, Origin]:
    """Match a trajectory with its reference and return the per-pair ENU errors.

    Parameters
    ----------
    trajectory : pandas.DataFrame
        Columns ``week, tow, x, y, z`` (s, ECEF m).
    reference : pandas.DataFrame
        Columns ``tow, x, y, z`` (s, ECEF m) and optionally ``week``; its first row is the origin.
        A :func:`~bcead.io.truth.static_reference` pairs with every estimate epoch.
    tolerance : float, default 0.01
        Time-matching tolerance, s.
    source : str, optional
        Name of the trajectory file, for error messages.

    Returns
    -------
    (pandas.DataFrame, Origin)
        One row per matched pair with :data:`ERROR_COLUMNS`, and the ENU origin.
    """
    if reference.empty:
        raise InputError(None, "the reference trajectory has no rows")
    reference = reference_at(reference, trajectory["week"].to_numpy(), trajectory["tow"].to_numpy())
    origin = origin_from_ecef(reference[["x", "y", "z"]].to_numpy(float)[0])
    t_est, t_ref = _time_bases(trajectory, reference, source)
    i_est, i_ref = match_times(t_est, t_ref, tolerance)
    if i_est.size == 0:
        raise InputError(source, f"no estimate epoch lies within {tolerance} s of a reference "
                                 f"epoch (estimate {t_est.min():.3f}..{t_est.max():.3f} s, "
                                 f"reference {t_ref.min():.3f}..{t_ref.max():.3f} s); "
                                 "check that both use the same time base")
    est = ecef_to_enu(trajectory[["x", "y", "z"]].to_numpy(float)[i_est], origin)
    ref = ecef_to_enu(reference[["x", "y", "z"]].to_numpy(float)[i_ref], origin)
    diff = ref - est
    frame = pd.DataFrame({
        "week": trajectory["week"].to_numpy("int64")[i_est],
        "tow": trajectory["tow"].to_numpy(float)[i_est],
        "ref_tow": reference["tow"].to_numpy(float)[i_ref],
        "dt": t_est[i_est] - t_ref[i_ref],
        "ref_e": ref[:, 0], "ref_n": ref[:, 1], "ref_u": ref[:, 2],
        "est_e": est[:, 0], "est_n": est[:, 1], "est_u": est[:, 2],
        "de": diff[:, 0], "dn": diff[:, 1], "du": diff[:, 2],
        "horizontal": np.hypot(diff[:, 0], diff[:, 1]),
        "spatial": np.sqrt(np.sum(diff * diff, axis=1)),
    })
    return frame, origin


def evaluate_run(trajectory: pd.DataFrame, reference: pd.DataFrame, *,
                 tolerance: float = DEFAULT_TOLERANCE_S,
                 source: str | None = None) -> tuple[pd.DataFrame, dict[str, object]]:
    """Per-epoch errors and the summary of one run.

    Returns
    -------
    (pandas.DataFrame, dict)
        The error table of :func:`epoch_errors` and a summary: the statistics of
        :func:`bcead.evaluate.stats.summarize` on ``horizontal``, ``n_estimate``, ``n_reference``,
        ``n_estimate_matched`` (estimate epochs with at least one partner), ``matched_share``
        (their share of the estimate's epochs; under :data:`MIN_MATCHED_SHARE` a warning says
        so, with the counts), ``tolerance_s``, ``origin`` and ``time_base`` (``static`` for a
        static reference).
    """
    errors, origin = epoch_errors(trajectory, reference, tolerance=tolerance, source=source)
    summary: dict[str, object] = dict(summarize(errors["horizontal"].to_numpy()))
    matched = int(pd.unique(errors["tow"] + SECONDS_PER_WEEK * errors["week"]).size)
    base = "gps-week-seconds" if "week" in reference.columns else "seconds-of-week"
    summary.update({
        "n_estimate": len(trajectory),
        "n_reference": len(reference),
        "n_estimate_matched": matched,
        "matched_share": matched / len(trajectory),
        "tolerance_s": float(tolerance),
        "origin": origin.as_dict(),
        "time_base": "static" if is_static(reference) else base,
    })
    _warn_unmatched(matched, len(trajectory), len(reference), tolerance, source)
    return errors, summary


def _warn_unmatched(matched: int, n_estimate: int, n_reference: int, tolerance: float,
                    source: str | None) -> None:
    if matched >= MIN_MATCHED_SHARE * n_estimate:
        return
    hint = (" (a one-row reference: score a static station with --static-reference X,Y,Z, or "
            "a dataset's static_reference)" if n_reference == 1 else "")
    log.warning("%s: the reference matches only %d of %d estimate epochs (%.1f %%, under "
                "%.0f %%) within %g s; the statistics cover those %d epochs only%s",
                source or "the trajectory", matched, n_estimate, 100.0 * matched / n_estimate,
                100.0 * MIN_MATCHED_SHARE, tolerance, matched, hint)
