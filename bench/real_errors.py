"""Why the estimators fail on real urban data: the embedded smartLoc Berlin Potsdamer Platz part 1.

For both preprocessings of the drive (``receiver``: the receiver's corrections, ``rtk``: RTKLIB's),
standard model, default settings:

1. **Code errors at the ground truth.** ``bcead.evaluate.code_errors.reference_code_errors``
   measures each pseudorange against the median of its constellation's other satellites. In an
   urban canyon most satellites carry a positive (NLOS / multipath) delay, so that median is
   itself biased. Here the receiver clock is also taken from the *clean* GPS satellites only
   (C/N0 >= 45 dB-Hz, or, independently of C/N0, elevation >= 45 deg), per epoch, smoothed by a
   centred running median over 5 s about a straight line; every further system gets one constant
   offset to GPS. The resulting error ``e`` shows the sign of the biases (NLOS: positive), their
   skew and how they go with C/N0, elevation and the file's own ``pr_variance``.
2. **Where the large horizontal errors come from**: per epoch the number of satellites, the
   GLONASS share, HDOP (one clock per system), the share of satellites with ``e`` above 20 m, and
   the horizontal error that the code errors alone give a snapshot least-squares fix at the ground
   truth (``e`` projected through the epoch's geometry); their rank correlations with each
   estimator's horizontal error; the share of the squared error (RMSE^2) carried by the worst 10 %
   of epochs, and where the maximum is.
3. **What the estimators down-weight**: the share down-weighted, the ROC AUC of ``1 - weight``
   and of the final code sigma as detectors of ``e > 10 m``, beside the AUC of C/N0 and elevation
   alone; the median ``e`` and C/N0 of the down-weighted and of the kept measurements.

    python -m bench.real_errors [--recordings receiver rtk] [--estimators l2 dcs mm bce bce-ad]
        [--json FILE]

Settings experiments (weighting models, masks, systems) on the same recordings:
``python -m bench.real_settings``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.stats import skew, spearmanr
from sklearn.metrics import roc_auc_score

from bcead.data.embedded import embedded_path
from bcead.estimators import make
from bcead.evaluate.code_errors import reference_code_errors, robust_std
from bcead.evaluate.match import match_times
from bcead.evaluate.rsos import evaluate_run
from bcead.files.atomic import write_text
from bcead.ingest import TableSource, load_table
from bcead.io.truth import read_reference
from bcead.obs import code_correction

RECORDINGS = {
    "receiver": ("smartloc-part1/Berlin_Potsdamer_Platz_part1_Input.txt.gz",
                 "smartloc-part1/Berlin_Potsdamer_Platz_part1_GT.txt.gz"),
    "rtk": ("smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_Input.txt.gz",
            "smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_GT.txt.gz"),
}
"""The embedded part-1 recordings: (Input, GT) of bcead.data.embedded."""
ESTIMATORS = ("l2", "dcs", "mm", "bce", "bce-ad")
BIASED_M = 20.0
"""A code error above this counts as a biased measurement in the epoch features, m."""
LARGE_M = 10.0
"""The label of the down-weighting AUCs: ``e`` above this, m."""
SEGMENT_S = 10.0
"""Length of the time segments of the error-over-time table, s."""


@dataclass(frozen=True)
class Recording:
    """An observation table with its ground truth."""

    name: str
    table: pd.DataFrame
    reference: pd.DataFrame


def load(name: str) -> Recording:
    """The observation table (``bcead observations`` defaults) and ground truth of a recording."""
    obs, truth = (str(embedded_path(p)) for p in RECORDINGS[name])
    return Recording(name, load_table(TableSource("smartloc", obs)),
                     read_reference(truth, fmt="smartloc"))


def _at_truth(rec: Recording) -> pd.DataFrame:
    """The table's rows at epochs matched to the truth, with ``raw`` = pseudorange - corrections
    - range from the true position (m) and the true position ``gx, gy, gz``."""
    epochs = rec.table.drop_duplicates("epoch")[["epoch", "tow"]]
    i, j = match_times(epochs["tow"].to_numpy(), rec.reference["tow"].to_numpy(), 0.01)
    first = np.unique(i, return_index=True)[1]
    truth = pd.DataFrame(rec.reference[["x", "y", "z"]].to_numpy()[j[first]],
                         columns=["gx", "gy", "gz"])
    truth["epoch"] = epochs["epoch"].to_numpy()[i[first]]
    rows = rec.table.merge(truth, on="epoch")
    geometric = np.linalg.norm(rows[["sat_x", "sat_y", "sat_z"]].to_numpy()
                               - rows[["gx", "gy", "gz"]].to_numpy(), axis=1)
    return rows.assign(raw=rows["pseudorange"].to_numpy() - code_correction(rows) - geometric)


def clean_clock_errors(rec: Recording,
                       clean: Callable[[pd.DataFrame], pd.Series] | None = None, *,
                       window_s: float = 5.0) -> pd.DataFrame:
    """Code error ``e`` of every measurement against a clock taken from clean satellites.

    Parameters
    ----------
    rec : Recording
    clean : callable, optional
        Rows of :func:`_at_truth` -> boolean Series: the satellites the clock is taken from
        (default C/N0 >= 45 dB-Hz).
    window_s : float
        Centred running median of the per-epoch GPS clock (about its straight-line fit), s.

    Returns
    -------
    DataFrame
        The rows of :func:`_at_truth` with ``clock`` and ``e`` (m); ``attrs['offsets_m']`` the
        constant offset of each further system to GPS (median over epochs of its clean
        satellites; NaN without any), ``attrs['isb_m']`` / ``attrs['isb_spread_m']`` GLONASS's and
        its robust spread over epochs.
    """
    rows = _at_truth(rec)
    clean = rows["snr"] >= 45.0 if clean is None else clean(rows)
    gps = rows[clean & (rows["system"] == "G")].groupby("epoch")["raw"].median()
    epochs = rows.drop_duplicates("epoch").set_index("epoch")["tow"].sort_index()
    step = float(np.median(np.diff(epochs.to_numpy())))
    window = max(1, round(window_s / step))
    clock = gps.reindex(epochs.index).interpolate(limit_direction="both")
    # the running median about a straight line, so the clock drift survives at both ends
    t = epochs.to_numpy()
    trend = np.polyval(np.polyfit(t, clock.to_numpy(), 1), t)
    clock = (clock - trend).rolling(window, center=True, min_periods=1).median() + trend
    rows["clock"] = clock.loc[rows["epoch"]].to_numpy()
    rows["e"] = rows["raw"] - rows["clock"]
    offsets, spreads = {}, {}
    for system in sorted(set(rows["system"]) - {"G"}):
        own = rows["system"] == system
        per_epoch = rows[clean & own].groupby("epoch")["e"].median()
        offsets[system] = float(np.median(per_epoch)) if len(per_epoch) else float("nan")
        spreads[system] = robust_std(per_epoch.to_numpy()) if len(per_epoch) else float("nan")
        rows.loc[own, "e"] -= offsets[system]
    rows.attrs = {"isb_m": offsets.get("R", float("nan")),
                  "isb_spread_m": spreads.get("R", float("nan")), "offsets_m": offsets}
    return rows


def error_statistics(e: np.ndarray) -> dict[str, float]:
    """Sign, skew and spread of code errors, m."""
    return {"n": int(e.size), "mean": float(e.mean()), "median": float(np.median(e)),
            "robust_std": robust_std(e), "skew": float(skew(e)),
            "share_above_5": float(np.mean(e > 5)), "share_below_-5": float(np.mean(e < -5)),
            "share_above_20": float(np.mean(e > 20)), "p99": float(np.percentile(e, 99))}


def code_error_report(rec: Recording) -> dict:
    """Section 1: code errors (median of others; clean clocks by C/N0 and by elevation)."""
    median_of_others = reference_code_errors(rec.table, rec.reference)["error"].to_numpy()
    by_cn0 = clean_clock_errors(rec)
    by_elevation = clean_clock_errors(rec, lambda rows: rows["elevation"] >= 45.0)
    groups = {}
    for name, mask in (("GPS", by_cn0["system"] == "G"), ("GLONASS", by_cn0["system"] == "R")):
        groups[name] = error_statistics(by_cn0.loc[mask, "e"].to_numpy())
    for lo, hi in ((0, 30), (30, 35), (35, 40), (40, 45), (45, 99)):
        mask = (by_cn0["snr"] >= lo) & (by_cn0["snr"] < hi)
        groups[f"C/N0 {lo}-{hi}"] = error_statistics(by_cn0.loc[mask, "e"].to_numpy())
    for lo, hi in ((0, 15), (15, 30), (30, 45), (45, 90)):
        mask = (by_cn0["elevation"] >= lo) & (by_cn0["elevation"] < hi)
        groups[f"elevation {lo}-{hi}"] = error_statistics(by_cn0.loc[mask, "e"].to_numpy())
    correlations = {c: float(spearmanr(by_cn0["e"], by_cn0[c]).statistic)
                    for c in ("snr", "elevation", "pr_variance") if by_cn0[c].nunique() > 1}
    return {"median_of_others": error_statistics(median_of_others),
            "clean_clock_cn0": error_statistics(by_cn0["e"].to_numpy()),
            "clean_clock_elevation": error_statistics(by_elevation["e"].to_numpy()),
            "isb_m": by_cn0.attrs["isb_m"], "isb_spread_m": by_cn0.attrs["isb_spread_m"],
            "groups": groups, "spearman_e": correlations,
            "pr_variance_values": sorted(float(v) for v in by_cn0["pr_variance"].unique())}


def epoch_features(errors: pd.DataFrame) -> pd.DataFrame:
    """Section 2: per epoch satellites, GLONASS share, HDOP, biased share and the horizontal
    error of a snapshot least-squares fix at the truth caused by the code errors ``e``."""
    out = []
    for epoch, rows in errors.groupby("epoch", sort=True):
        origin = rows[["gx", "gy", "gz"]].to_numpy()[0]
        los = rows[["sat_x", "sat_y", "sat_z"]].to_numpy() - origin
        los /= np.linalg.norm(los, axis=1)[:, None]
        systems = sorted(rows["system"].unique())
        clocks = (rows["system"].to_numpy()[:, None] == np.array(systems)[None, :]).astype(float)
        design = np.hstack([-los @ _enu_axes(origin), clocks])
        features = {"epoch": epoch, "tow": rows["tow"].iloc[0], "n_sat": len(rows),
                    "glonass_share": float(np.mean(rows["system"] == "R")),
                    "biased_share": float(np.mean(rows["e"] > BIASED_M)),
                    "hdop": np.nan, "snapshot_error": np.nan}
        if len(rows) > design.shape[1]:
            cov = np.linalg.pinv(design.T @ design)
            shift = cov @ design.T @ rows["e"].to_numpy()
            features.update(hdop=float(np.sqrt(cov[0, 0] + cov[1, 1])),
                            snapshot_error=float(np.hypot(shift[0], shift[1])))
        out.append(features)
    return pd.DataFrame(out)


def _enu_axes(ecef: np.ndarray) -> np.ndarray:
    """Columns: the east, north and up unit vectors at ``ecef`` (spherical latitude)."""
    x, y, z = ecef
    lat, lon = np.arctan2(z, np.hypot(x, y)), np.arctan2(y, x)
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    return np.array([[-so, -sl * co, cl * co], [co, -sl * so, cl * so], [0.0, cl, sl]])


def estimator_report(rec: Recording, name: str, errors: pd.DataFrame,
                     features: pd.DataFrame) -> dict:
    """Sections 2 and 3 for one estimator: accuracy, run time, where the error is, what it
    down-weights."""
    t0 = time.perf_counter()
    est = make(name, None).fit(rec.table)
    seconds = time.perf_counter() - t0
    per_epoch, summary = evaluate_run(est.trajectory_, rec.reference)
    h = features.merge(per_epoch[["tow", "horizontal"]], on="tow")
    worst = np.sort(h["horizontal"].to_numpy() ** 2)[::-1]
    at_max = h.loc[h["horizontal"].idxmax()]
    segment = (h["tow"] // SEGMENT_S * SEGMENT_S).astype(int)
    by_segment = h.groupby(segment)["horizontal"].mean()
    rank = {c: float(spearmanr(h["horizontal"], h[c], nan_policy="omit").statistic)
            for c in ("n_sat", "glonass_share", "hdop", "biased_share", "snapshot_error")}
    m = est.measurements_.merge(errors[["epoch", "sat", "e"]], on=["epoch", "sat"])
    large = (m["e"] > LARGE_M).to_numpy()
    down = m["downweighted"].to_numpy(bool)
    return {"median": summary["median"], "rmse": summary["rmse"], "max": summary["max"],
            "p95": summary["p95"], "seconds": seconds,
            "worst_10pct_share_of_mse": float(worst[:max(1, len(worst) // 10)].sum()
                                              / worst.sum()),
            "max_at_tow": float(at_max["tow"]), "max_epoch_n_sat": int(at_max["n_sat"]),
            "max_epoch_biased_share": float(at_max["biased_share"]),
            "spearman_error_vs": rank,
            "segment_mean_error": {str(k): float(v) for k, v in by_segment.items()},
            "downweighted_share": float(down.mean()),
            "auc_1_minus_weight": _auc(large, -m["weight"].to_numpy(float)),
            "auc_final_sigma": _auc(large, m["code_sigma_final"].to_numpy(float)),
            "auc_low_cn0": _auc(large, -m["snr"].to_numpy(float)),
            "auc_low_elevation": _auc(large, -m["elevation"].to_numpy(float)),
            "e_median_down_kept": [_median(m.loc[down, "e"]), _median(m.loc[~down, "e"])],
            "cn0_mean_down_kept": [_mean(m.loc[down, "snr"]), _mean(m.loc[~down, "snr"])]}


def _auc(label: np.ndarray, score: np.ndarray) -> float:
    if label.all() or not label.any() or np.ptp(score) == 0:
        return float("nan")
    return float(roc_auc_score(label, score))


def _median(values: pd.Series) -> float:
    return float(values.median()) if len(values) else float("nan")


def _mean(values: pd.Series) -> float:
    return float(values.mean()) if len(values) else float("nan")


def report(names: list[str], estimators: list[str]) -> dict:
    """Every section for every recording."""
    out = {}
    for name in names:
        rec = load(name)
        errors = clean_clock_errors(rec)
        features = epoch_features(errors)
        segment = (features["tow"] // SEGMENT_S * SEGMENT_S).astype(int)
        segments = features.groupby(segment)[["n_sat", "biased_share", "snapshot_error"]].mean()
        out[name] = {"code_errors": code_error_report(rec),
                     "epochs": {"n": len(features), "n_sat_median": float(
                         features["n_sat"].median()), "hdop_median": float(
                         features["hdop"].median())},
                     "segments": {str(k): {c: float(v) for c, v in row.items()}
                                  for k, row in segments.iterrows()},
                     "estimators": {e: estimator_report(rec, e, errors, features)
                                    for e in estimators}}
    return out


def print_report(result: dict) -> None:
    """The report as Markdown tables."""
    for name, r in result.items():
        c = r["code_errors"]
        print(f"\n## {name}: code errors at the ground truth (m)\n")
        print("| clock from | mean | median | robust std | skew | >+5 m | <-5 m | >+20 m |")
        print("|---|---:|---:|---:|---:|---:|---:|---:|")
        for label, key in (("median of the others", "median_of_others"),
                           ("C/N0 >= 45 satellites", "clean_clock_cn0"),
                           ("elevation >= 45 satellites", "clean_clock_elevation")):
            s = c[key]
            print(f"| {label} | {s['mean']:.1f} | {s['median']:.1f} | {s['robust_std']:.1f} | "
                  f"{s['skew']:.2f} | {s['share_above_5']:.2f} | {s['share_below_-5']:.2f} | "
                  f"{s['share_above_20']:.2f} |")
        print(f"\nGLONASS - GPS offset {c['isb_m']:.2f} m (spread over epochs "
              f"{c['isb_spread_m']:.2f} m); Spearman of e with "
              + ", ".join(f"{k} {v:.2f}" for k, v in c["spearman_e"].items())
              + f"; pr_variance values {c['pr_variance_values']}\n")
        print("| group (clock: C/N0 >= 45) | n | mean | median | robust std | >+5 m | >+20 m |")
        print("|---|---:|---:|---:|---:|---:|---:|")
        for label, s in c["groups"].items():
            print(f"| {label} | {s['n']} | {s['mean']:.1f} | {s['median']:.1f} | "
                  f"{s['robust_std']:.1f} | {s['share_above_5']:.2f} | "
                  f"{s['share_above_20']:.2f} |")
        print(f"\n## {name}: estimators ({r['epochs']['n']} epochs, median "
              f"{r['epochs']['n_sat_median']:.0f} satellites, HDOP "
              f"{r['epochs']['hdop_median']:.2f})\n")
        print("| estimator | median | RMSE | max | s | worst 10 % of MSE | max at t (biased "
              "share) | rho(err, snapshot err) | rho(err, biased share) | rho(err, HDOP) | "
              "down-weighted | AUC 1-w | AUC sigma | AUC low C/N0 | e down / kept |")
        print("|---" * 15 + "|")
        for est, s in r["estimators"].items():
            rho = s["spearman_error_vs"]
            print(f"| {est} | {s['median']:.2f} | {s['rmse']:.2f} | {s['max']:.1f} | "
                  f"{s['seconds']:.1f} | {s['worst_10pct_share_of_mse']:.2f} | "
                  f"{s['max_at_tow']:.1f} ({s['max_epoch_biased_share']:.2f}) | "
                  f"{rho['snapshot_error']:.2f} | {rho['biased_share']:.2f} | "
                  f"{rho['hdop']:.2f} | {s['downweighted_share']:.2f} | "
                  f"{s['auc_1_minus_weight']:.2f} | {s['auc_final_sigma']:.2f} | "
                  f"{s['auc_low_cn0']:.2f} | {s['e_median_down_kept'][0]:.1f} / "
                  f"{s['e_median_down_kept'][1]:.1f} |")


def print_segments(name: str, r: dict) -> None:
    """Mean horizontal error per time segment beside the segment's code-error features."""
    estimators = list(r["estimators"])
    print(f"\n## {name}: mean horizontal error (m) per {SEGMENT_S:g}-s segment\n")
    print("| from t (s) | satellites | share e > 20 m | snapshot error at truth | "
          + " | ".join(estimators) + " |")
    print("|---:|---:|---:|---:|" + "---:|" * len(estimators))
    for start, f in r["segments"].items():
        errors = " | ".join(f"{r['estimators'][e]['segment_mean_error'][start]:.1f}"
                            for e in estimators)
        print(f"| {start} | {f['n_sat']:.1f} | {f['biased_share']:.2f} | "
              f"{f['snapshot_error']:.1f} | {errors} |")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--recordings", nargs="+", choices=list(RECORDINGS),
                        default=list(RECORDINGS))
    parser.add_argument("--estimators", nargs="+", default=list(ESTIMATORS))
    parser.add_argument("--json", help="also write the figures to this JSON file")
    args = parser.parse_args(argv)
    result = report(args.recordings, args.estimators)
    print_report(result)
    for name, r in result.items():
        print_segments(name, r)
    if args.json:
        write_text(args.json, json.dumps(result, indent=1, sort_keys=True) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
