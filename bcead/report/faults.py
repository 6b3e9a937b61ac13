"""Does an estimator down-weight the faulty measurements? Precision / recall vs replay labels.

Replay and demo data carry, per measurement, the injected errors and a ``fault`` label
(``|code error| > 3 x`` the thermal code noise of that measurement; bcead.replay). Each estimator's
per-measurement results say which measurements it ``downweighted`` (final code sigma above
``diagnostics.downweight_ratio`` times the reference sigma; bcead.settings). Over the measurements
the estimator used, joined with the labels by GPS week, time (to the millisecond) and satellite:

- precision = down-weighted and faulty / down-weighted (NaN if it down-weights nothing),
- recall = down-weighted and faulty / faulty, F1 their harmonic mean.

L2 never down-weights, so its recall is 0 and its precision undefined: it is the baseline.
"""

from __future__ import annotations

from collections.abc import Mapping
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.constants import SECONDS_PER_WEEK
from bcead.errors import InputError
from bcead.files.parquet import read_parquet
from bcead.report import tables

__all__ = ["DETECTION_ROWS", "LABEL_COLUMNS", "detection", "detection_table", "join_labels",
           "read_labels", "write_all"]

LABEL_COLUMNS = ("week", "tow", "sat", "fault")
"""Columns of the replay labels used here."""

DETECTION_ROWS = ("precision", "recall", "f1", "n_measurements", "n_faults", "n_downweighted",
                  "true_positives", "fault_share", "downweighted_share")
"""Rows of the detection table, in order."""

MS_PER_WEEK = round(SECONDS_PER_WEEK * 1000)
"""Milliseconds per GPS week (the row keys' time unit)."""


def read_labels(path: str | PathLike) -> pd.DataFrame:
    """Replay labels (Parquet) with at least :data:`LABEL_COLUMNS`."""
    return read_parquet(path, LABEL_COLUMNS, "replay labels")


def _keys(frames: list[pd.DataFrame]) -> list[np.ndarray]:
    """One int64 key per row, (GPS week, time to the ms, satellite), comparable across frames."""
    sats = np.unique(np.concatenate([f["sat"].astype(str).to_numpy() for f in frames]))
    keys = []
    for f in frames:
        ms = np.rint(f["tow"].to_numpy(float) * 1000.0).astype(np.int64)
        t = f["week"].to_numpy(np.int64) * MS_PER_WEEK + ms
        code = np.searchsorted(sats, f["sat"].astype(str).to_numpy())
        keys.append(t * len(sats) + code)
    return keys


def join_labels(measurements: pd.DataFrame, labels: pd.DataFrame,
                source: str | None = None) -> pd.DataFrame:
    """The labels row of every measurement (same order); every measurement must have one."""
    label_keys, keys = _keys([labels, measurements])
    order = np.argsort(label_keys, kind="stable")
    sorted_keys = label_keys[order]
    if np.any(np.diff(sorted_keys) == 0):
        raise InputError(source, "replay labels hold a (week, tow, satellite) twice")
    pos = np.clip(np.searchsorted(sorted_keys, keys), 0, max(len(sorted_keys) - 1, 0))
    found = (sorted_keys[pos] == keys) if len(sorted_keys) else np.zeros(len(keys), bool)
    if not found.all():
        first = measurements.iloc[int(np.flatnonzero(~found)[0])]
        raise InputError(source, f"{int((~found).sum())} measurements have no replay label "
                                 f"(first: week {first['week']} tow {first['tow']:.3f} "
                                 f"{first['sat']}); were the labels made by the same "
                                 "simulation?")
    rows = order[pos]
    return pd.DataFrame({"fault": labels["fault"].to_numpy(bool)[rows]})


def detection(measurements: pd.DataFrame, labels: pd.DataFrame,
              source: str | None = None) -> dict[str, float]:
    """Precision, recall, F1 and counts of one estimator's down-weighting (see module doc)."""
    fault = join_labels(measurements, labels, source)["fault"].to_numpy(bool)
    flagged = measurements["downweighted"].to_numpy(bool)
    tp = int(np.sum(fault & flagged))
    n_flag, n_fault, n = int(flagged.sum()), int(fault.sum()), int(fault.size)
    precision = tp / n_flag if n_flag else float("nan")
    recall = tp / n_fault if n_fault else float("nan")
    f1 = (2 * precision * recall / (precision + recall)
          if n_flag and n_fault and (precision + recall) > 0 else float("nan"))
    return {"precision": precision, "recall": recall, "f1": f1, "n_measurements": n,
            "n_faults": n_fault, "n_downweighted": n_flag, "true_positives": tp,
            "fault_share": n_fault / n if n else float("nan"),
            "downweighted_share": n_flag / n if n else float("nan")}


def detection_table(labels: pd.DataFrame,
                    measurements: Mapping[str, pd.DataFrame]) -> pd.DataFrame:
    """Rows :data:`DETECTION_ROWS`, one column per estimator id."""
    results = {name: detection(frame, labels, name) for name, frame in measurements.items()}
    data = {name: [result[r] for r in DETECTION_ROWS] for name, result in results.items()}
    return pd.DataFrame(data, index=list(DETECTION_ROWS), dtype="float64")


def write_all(table: pd.DataFrame, stem: str | PathLike, *, title: str, label: str,
              csv_decimals: int = 3, decimals: int = 2) -> list[Path]:
    """CSV / Markdown / LaTeX of the detection table (best precision / recall / F1 green)."""
    return tables.write_all(table, stem, title=title, label=label, csv_decimals=csv_decimals,
                            decimals=decimals)
