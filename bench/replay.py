"""Replay benchmark and calibration report: run time, positioning error, metadata informativeness.

For each drive and variant (all files are replays, named ``replay_*``):

- the time to generate the replay, RINEX + labels + ``_w_ss.gtsam`` (target: under 60 s for a
  30-minute 10-Hz drive; wall clock on a shared machine);
- the ``standard`` path: the replayed RINEX -> :func:`bcead.ingest.load_table` (broadcast
  ephemerides, default settings) -> solve_spp, and the L2 batch estimator (default settings):
  horizontal error median / p95 / max;
- the ``paper`` path: the replay's ``_w_ss.gtsam`` -> :func:`bcead.ingest.load_table` -> L2 with the
  ``authors`` preset: horizontal error median / variance / max (the paper's statistics);
- fault fractions of the tracked measurements: the label ``|code_error| > 3 code_sigma`` and
  ``|code_error| > 5 m``;
- the ROC AUC of C/N0, elevation and |SPP code residual| used alone as detectors of the label;
- the residual mixture of the paper path: the L2 residuals ``[range, phase]`` (iteration 0 of
  the authors' BCE) clustered with :func:`bcead.learn.vdp.fit_vdp` and the authors' priors
  (libcluster defaults), reported next to the authors' own iteration-0 models of drive 1
  ([BCE] examples/test_gnss_bce.cpp, "Reference models"): the calibration data of the receivers.

Horizontal errors are scored as the workflow scores them (:func:`bcead.evaluate.rsos.
evaluate_run`: ENU about the first reference point, every epoch pair within 10 ms). The drive
files come from the data mirror or the pinned download (:func:`bench.data.public_file`).

    python -m bench.replay [--drives 1 2 3] [--variants lq hq] [--no-l2] [--no-paper]
        [--no-mixture] [--fill-gaps S] [--persistent-code-bias M] [--seed 1] [--json FILE]

``--fill-gaps S`` replays with ``ReplayOptions(fill_gaps_s=S)`` (receiver epochs through the
reference's gaps of up to S s; default 0: the reference's epochs, its gaps kept).
``--persistent-code-bias M`` adds the optional per-satellite persistent code error of standard
deviation M metres (``ReplayOptions.persistent_code_bias_m``; docs/replay.md, "Persistent code
errors").
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
from sklearn.metrics import roc_auc_score

from bcead.evaluate.code_errors import robust_std
from bcead.evaluate.rsos import evaluate_run
from bcead.evaluate.stats import EXTRA_STATISTICS, PAPER_STATISTICS
from bcead.files.atomic import write_text
from bcead.ingest import TableSource, load_table
from bcead.io.truth import read_reference
from bcead.model.settings import ObservationSettings
from bcead.model.spp import solve_spp
from bcead.obs import code_correction
from bcead.replay.drive import replay_drive
from bcead.replay.scenario import NOMINAL, ReplayOptions
from bench.data import public_file


def wvu_file(path: str) -> Path:
    """A public file of the WVU release (mirror, user cache or pinned download)."""
    return public_file(path)


def scores(trajectory: pd.DataFrame, reference: pd.DataFrame) -> dict:
    """The workflow's statistics of a trajectory against its reference (bcead.evaluate)."""
    _, summary = evaluate_run(trajectory, reference)
    return {k: summary[k] for k in (*PAPER_STATISTICS, *EXTRA_STATISTICS)}


def fault_report(labels: pd.DataFrame) -> dict:
    """Fault fractions of the tracked measurements (label, and |code error| > 5 m)."""
    tracked = labels[labels["tracked"]]
    return {"fault_rate": float(tracked["fault"].mean()),
            "error_over_5m": float((tracked["code_error"].abs() > 5.0).mean()),
            "nlos_rate": float((tracked["state"] == "nlos").mean())}


def auc_report(table: pd.DataFrame, spp: pd.DataFrame, labels: pd.DataFrame) -> dict:
    """ROC AUC of single metadata (and of the SPP residual) as detectors of the fault label."""
    pos = spp.set_index("tow")[["x", "y", "z", "clock"]]
    rows = table.join(pos, on="tow", how="inner")
    sat = rows[["sat_x", "sat_y", "sat_z"]].to_numpy()
    rng = np.linalg.norm(sat - rows[["x", "y", "z"]].to_numpy(), axis=1)
    resid = rows["pseudorange"] - (rng + rows["clock"] + code_correction(rows))
    merged = rows.assign(resid=resid).merge(labels[["tow", "sat", "fault"]], on=["tow", "sat"])
    y = merged["fault"].to_numpy(bool)
    if y.all() or not y.any():
        return {}
    return {"auc_cn0": float(roc_auc_score(y, -merged["snr"])),
            "auc_elevation": float(roc_auc_score(y, -merged["elevation"])),
            "auc_abs_residual": float(roc_auc_score(y, np.abs(merged["resid"])))}


PUBLISHED_MIXTURES = {
    (1, "hq"): {"weights": [0.8355, 0.1645], "range_var": [1.6155, 22.85],
                "phase_var": [1.689e-4, 7.68e-4]},
    (1, "lq"): {"weights": [0.719, 0.170, 0.091, 0.0197], "range_var": [24.1, None, None, None],
                "phase_var": [2.84e-4, None, None, None], "other_range_var": 550.0},
}
"""The authors' iteration-0 VDP models of the L2 residuals ([BCE] examples/test_gnss_bce.cpp): of
drive 1 only; the LQ covariances are published for the dominant cluster (and one of 550 m^2)."""


def residual_mixture(measurements: pd.DataFrame, settings) -> dict:
    """VDP model of the L2 residuals ``[range, phase]`` (m) with the settings' priors.

    Clusters by descending weight: normalised weights, means (m), covariances (m^2), counts.
    """
    from bcead.learn import fit_vdp

    data = measurements[["code_residual_first", "phase_residual_first"]].to_numpy(float)
    v = settings.bce.vdp
    t0 = time.perf_counter()
    fit = fit_vdp(data, alpha=v.alpha, beta0=v.beta0, nu0=v.nu0, w0_inv_scale=v.w0_inv_scale,
                  tol=v.tol, split_iterations=v.split_iterations, prune=v.prune,
                  min_split_count=v.min_split_count, max_clusters=v.max_clusters,
                  cell_size=v.cell_size, refine_passes=v.refine_passes)
    order = np.argsort(-fit.counts, kind="stable")
    w = np.asarray(fit.weights_normalized)[order]
    cov = np.asarray(fit.covariances)[order]
    return {"n": len(data), "fit_s": time.perf_counter() - t0, "weights": w.tolist(),
            "means": np.asarray(fit.means)[order].tolist(),
            "range_var": cov[:, 0, 0].tolist(), "phase_var": cov[:, 1, 1].tolist(),
            "corr": (cov[:, 0, 1] / np.sqrt(cov[:, 0, 0] * cov[:, 1, 1])).tolist(),
            "counts": np.asarray(fit.counts)[order].tolist(),
            "resid_range_std": float(np.std(data[:, 0])),
            "resid_range_mad": robust_std(data[:, 0]),
            "resid_phase_mad": robust_std(data[:, 1])}


def paper_l2(gtsam_path: Path, truth: pd.DataFrame, mixture: bool = True) -> dict:
    """L2 in the authors' paper mode on a replay's ``.gtsam`` file: error statistics and the
    residual mixture (:func:`residual_mixture`)."""
    from bcead.estimators import make
    from bcead.settings import Settings

    table = load_table(TableSource("gtsam", str(gtsam_path),
                                   settings=ObservationSettings(nominal=tuple(NOMINAL))))
    settings = Settings.from_mapping({"preset": "authors"})
    est = make("l2", settings).fit(table)
    out = scores(est.trajectory_, truth)
    if mixture:
        out["mixture"] = residual_mixture(est.measurements_, settings)
    return out


def mixture_lines(r: dict) -> list[str]:
    """The replay's residual mixture next to the published one (where there is one)."""
    mix = r.get("paper_l2", {}).get("mixture")
    if not mix:
        return []
    lines = [f"  residual mixture (VDP, {mix['n']} residuals, {mix['fit_s']:.0f} s; robust sigma "
             f"range {mix['resid_range_mad']:.2f} m, phase {100 * mix['resid_phase_mad']:.2f} cm):"]
    for k, (w, rv, pv) in enumerate(zip(mix["weights"], mix["range_var"], mix["phase_var"],
                                        strict=True)):
        mean = mix["means"][k][0]
        lines.append(f"    replay    k={k}: w {w:.4f}  S_range {rv:9.3f} m2 (sigma "
                     f"{np.sqrt(rv):5.2f} m)  S_phase {pv:.3e} m2  mean {mean:+.2f} m")
    pub = PUBLISHED_MIXTURES.get((r["drive"], r["variant"]))
    if pub:
        for k, w in enumerate(pub["weights"]):
            rv, pv = pub["range_var"][k], pub["phase_var"][k]
            text = (f"S_range {rv:9.3f} m2 (sigma {np.sqrt(rv):5.2f} m)  S_phase {pv:.3e} m2"
                    if rv is not None else "(covariance not published)")
            lines.append(f"    published k={k}: w {w:.4f}  {text}")
        if "other_range_var" in pub:
            lines.append(f"    published: one cluster has S_range {pub['other_range_var']} m2")
    return lines


def run_one(drive: int, variant: str, seed: int, l2: bool, paper: bool, folder: Path,
            mixture: bool = True, fill_gaps_s: float = 0.0,
            persistent_code_bias_m: float = 0.0) -> dict:
    """Generate one replay and measure everything the module doc lists."""
    shared = {name: wvu_file(f"shared_data/{name}")
              for name in ("brdc.18n", "rapid.sp3", "p1c1_12.DCB", "p1p2_12.DCB")}
    reference = wvu_file(f"truth/drive_{drive}.xyz")
    stem = folder / f"replay_drive_{drive}_{variant}"
    out, labels_path = Path(f"{stem}.19O"), Path(f"{stem}_labels.parquet")
    gtsam_ss = Path(f"{stem}_w_ss.gtsam")
    t0 = time.perf_counter()
    replay_drive(reference=reference, nav_path=shared["brdc.18n"], sp3_path=shared["rapid.sp3"],
                 dcb_paths=[shared["p1c1_12.DCB"], shared["p1p2_12.DCB"]], out=out,
                 labels=labels_path, variant=variant, seed=seed,
                 gtsam_ss=gtsam_ss if paper else None,
                 options=ReplayOptions(fill_gaps_s=fill_gaps_s,
                                       persistent_code_bias_m=persistent_code_bias_m))
    generate_s = time.perf_counter() - t0
    table = load_table(TableSource("rinex", str(out), nav=str(shared["brdc.18n"])))
    spp = solve_spp(table)
    truth = read_reference(reference)
    labels = pd.read_parquet(labels_path)
    result = {"drive": drive, "variant": variant, "seed": seed, "fill_gaps_s": fill_gaps_s,
              "persistent_code_bias_m": persistent_code_bias_m,
              "duration_s": float(truth["tow"].iloc[-1] - truth["tow"].iloc[0]),
              "generate_s": generate_s, "spp": scores(spp, truth), **fault_report(labels),
              **auc_report(table, spp, labels)}
    if l2:
        from bcead.estimators import make

        t1 = time.perf_counter()
        est = make("l2").fit(table)
        result["l2"] = scores(est.trajectory_, truth)
        result["l2_s"] = time.perf_counter() - t1
    if paper:
        result["paper_l2"] = paper_l2(gtsam_ss, truth, mixture)
    return result


def summary_line(r: dict) -> str:
    """One line of the report for a result of :func:`run_one`."""
    s = r["spp"]
    line = (f"drive {r['drive']} {r['variant']}: {r['duration_s']:.0f} s replayed in "
            f"{r['generate_s']:.1f} s; SPP {s['median']:.2f} / {s['p95']:.2f} / {s['max']:.1f} m")
    if "l2" in r:
        e = r["l2"]
        line += f"; L2 {e['median']:.2f} / {e['p95']:.2f} / {e['max']:.1f} m"
    if "paper_l2" in r:
        e = r["paper_l2"]
        line += (f"; paper L2 {e['median']:.2f} m, var {e['variance']:.2f} m2, "
                 f"max {e['max']:.1f} m")
    line += (f"; faults {100 * r['fault_rate']:.1f} %, |code error| > 5 m "
             f"{100 * r['error_over_5m']:.1f} %, NLOS {100 * r['nlos_rate']:.1f} %")
    if "auc_cn0" in r:
        line += (f"; AUC C/N0 {r['auc_cn0']:.2f}, elevation {r['auc_elevation']:.2f}, "
                 f"|residual| {r['auc_abs_residual']:.2f}")
    return line


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--drives", type=int, nargs="*", default=[1, 2, 3])
    parser.add_argument("--variants", nargs="*", default=["lq", "hq"])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--no-l2", action="store_true", help="skip the standard-mode L2")
    parser.add_argument("--no-paper", action="store_true", help="skip the paper-mode L2")
    parser.add_argument("--no-mixture", action="store_true",
                        help="skip the VDP model of the paper-mode L2 residuals")
    parser.add_argument("--fill-gaps", type=float, default=0.0, metavar="S",
                        help="fill the reference's gaps of up to S s with receiver epochs")
    parser.add_argument("--persistent-code-bias", type=float, default=0.0, metavar="M",
                        help="per-satellite persistent code error, standard deviation in m")
    parser.add_argument("--json", help="write the results as JSON")
    args = parser.parse_args(argv)
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for drive in args.drives:
            for variant in args.variants:
                r = run_one(drive, variant, args.seed, not args.no_l2, not args.no_paper,
                            Path(tmp), not args.no_mixture, args.fill_gaps,
                            args.persistent_code_bias)
                results.append(r)
                print("\n".join([summary_line(r), *mixture_lines(r)]), flush=True)
    if args.json:
        write_text(args.json, json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
