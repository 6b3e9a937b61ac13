"""What a fit gives the commands: :class:`FitResult` (``RobustEstimator.result_``).

The commands serialise it with :mod:`bcead.runs` (trajectory CSV, diagnostics and timings JSON,
measurements Parquet); a new diagnostics field is one key of :meth:`FitResult.diagnostics`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["TABLE_ATTRS", "WALL_TIMES", "FitResult"]

WALL_TIMES = ("time_s", "profile_s")
"""History keys holding wall times: in the timings, never in the diagnostics."""
TABLE_ATTRS = ("format", "iono_model", "cn0_from_ssi", "code_noise_factor", "phase_noise_factor")
"""Attributes of the observation table the diagnostics repeat (those present): how its
observables were made (e.g. ``cn0_from_ssi``: measurements whose C/N0 would be a RINEX
signal-strength digit, and whether the table kept it)."""


@dataclass(frozen=True)
class FitResult:
    """One estimator's run on one table.

    Attributes
    ----------
    estimator : str
        The estimator's registry name.
    settings : dict
        The settings it ran with (``Settings.to_dict()``).
    layout : dict
        Measurements, epochs, ambiguities, observables, systems and state names of the problem.
    motion : dict
        The motion model's summary at the final state (``Problem.motion_summary``).
    history : list of dict
        Per iteration (0 = l2): cost, linearisations, clusters, selected features, ... and the
        wall ``time_s`` per stage and ``profile_s`` per step (see
        :class:`bcead.core.base.RobustEstimator`); entry 0 the ``start`` and its cost.
    trajectory, measurements : DataFrame
        ``week, tow, x, y, z, clock`` per epoch; the per-measurement results.
    table : dict
        The table's :data:`TABLE_ATTRS`.
    position_covariance : ndarray (n_epochs, 3, 3) or None
        Marginal covariance of each epoch's ECEF position, m^2
        (:meth:`bcead.core.base.RobustEstimator.position_covariance`).
    """

    estimator: str
    settings: dict
    layout: dict
    motion: dict
    history: list[dict]
    trajectory: pd.DataFrame
    measurements: pd.DataFrame
    converged: bool = True
    """Every solve converged and the robust iterations settled (``RobustEstimator.converged_``)."""
    table: dict = field(default_factory=dict)
    position_covariance: np.ndarray | None = None

    def diagnostics(self, table: str | Path) -> dict:
        """The diagnostics document of a run on the table file ``table``: settings, layout,
        the history without wall times, and a summary (deterministic given the inputs)."""
        history = [{k: v for k, v in h.items() if k not in WALL_TIMES} for h in self.history]
        flags = self.measurements["downweighted"]
        return {"estimator": self.estimator, "table": Path(table).name,
                "table_attrs": dict(self.table), "settings": self.settings,
                "layout": self.layout, "motion": self.motion, "history": history,
                "summary": {"robust_iterations": history[-1]["iteration"],
                            "linearizations": int(sum(h["linearizations"] for h in history)),
                            "start": history[0].get("start"),
                            "start_cost": history[0].get("start_cost"),
                            "final_cost": history[-1]["cost"], "converged": self.converged,
                            "n_downweighted": int(flags.sum())}}

    def solution(self) -> pd.DataFrame:
        """The trajectory with what its run files add (:data:`bcead.runs.TRAJECTORY`, the
        ``.pos`` file): WGS-84 ``lat_deg``, ``lon_deg``, ``height_m`` (ellipsoidal); the
        position covariance in the local east-north-up frame of the estimate ``cov_ee cov_nn
        cov_uu cov_en cov_eu cov_nu`` (m^2) and ``sd_horizontal_m = sqrt(cov_ee + cov_nn)``
        (NaN without a covariance); ``ns``, the satellites in the fit at the epoch."""
        import pymap3d

        out = self.trajectory.copy()
        xyz = out[["x", "y", "z"]].to_numpy(float)
        lat, lon, height = pymap3d.ecef2geodetic(xyz[:, 0], xyz[:, 1], xyz[:, 2])
        out["lat_deg"], out["lon_deg"], out["height_m"] = lat, lon, height
        cov = (np.full((len(out), 3, 3), np.nan) if self.position_covariance is None
               else _enu(self.position_covariance, np.radians(lat), np.radians(lon)))
        for name, (a, b) in {"ee": (0, 0), "nn": (1, 1), "uu": (2, 2), "en": (0, 1),
                             "eu": (0, 2), "nu": (1, 2)}.items():
            out[f"cov_{name}"] = cov[:, a, b]
        out["sd_horizontal_m"] = np.sqrt(out["cov_ee"] + out["cov_nn"])
        counts = self.measurements.groupby(["week", "tow"]).size()
        index = pd.MultiIndex.from_arrays([out["week"], out["tow"]])
        out["ns"] = counts.reindex(index, fill_value=0).to_numpy(np.int64)
        return out

    def timings(self) -> dict:
        """The wall times per stage of every iteration (s)."""
        return {"estimator": self.estimator,
                "iterations": [{"iteration": h["iteration"], **h["time_s"],
                                "profile_s": h.get("profile_s", {})} for h in self.history]}


def _enu(cov: np.ndarray, lat: np.ndarray, lon: np.ndarray) -> np.ndarray:
    """(N, 3, 3) ECEF covariances rotated into east-north-up at geodetic ``lat``, ``lon``
    (rad): ``R C R'``."""
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    zero = np.zeros_like(lat)
    rot = np.stack([np.stack([-so, co, zero], -1),
                    np.stack([-sl * co, -sl * so, cl], -1),
                    np.stack([cl * co, cl * so, sl], -1)], -2)
    return rot @ cov @ np.transpose(rot, (0, 2, 1))
