"""Why the clustering estimators lose to L2 in the paper model on the replays: the ionosphere.

Replays one drive (default: drive 1 ``lq``, seed 10, as the committed ``replay_drive_1_lq_paper``)
once per ``--ionosphere`` case (:data:`CASES`: the replay's ``ReplayOptions.ionosphere`` and
whether the paper model subtracts the file's Klobuchar term, as the authors' model does from
code AND phase):

- ``residual``: the committed replay (code error I + K, phase K - I; I the true delay,
  Klobuchar x (1 + r), K the Klobuchar term);
- ``none``: no ionospheric error in code or phase (no delay replayed, no term subtracted);
- ``none-model-term``: no delay replayed, the authors' term still subtracted (K in both);
- ``klobuchar``: the true delay is the broadcast model (code 2 K, phase 0: the doubled term);

reads its ``_w_ss.gtsam`` file as ``bcead observations`` does and runs L2, BCE and
BCE-AD with the ``authors`` preset (paper model), plus BCE-AD with the redundancy correction
(``bce_ad.redundancy: cluster``, optional and not in the preset). For each run: the median,
variance and maximum of the horizontal error against the reference (``bcead.evaluate``, 10-ms
matching), the robust iterations, and the phase noise the estimator used, as the median over the
measurements of the a-priori and of the final phase sigma (mm), and BCE's dominant cluster at
its first and last model. For the replay: the rms of the ionospheric error the paper model
leaves in code and phase (the labels' ``iono`` against the file's Klobuchar term).

    python -m bench.bce_vs_l2 [--drive 1] [--variant lq] [--seed 10]
        [--ionosphere residual none] [--no-redundancy] [--mirror DIR] [--json FILE]

Measured figures and their reading: docs/bce-vs-l2.md.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.estimators import make
from bcead.evaluate.rsos import evaluate_run
from bcead.ingest import TableSource, load_table
from bcead.io.truth import read_reference
from bcead.model.settings import ObservationSettings
from bcead.replay.drive import replay_drive
from bcead.replay.scenario import NOMINAL, ReplayOptions
from bcead.settings import Settings
from bench.timing import emit

MIRROR = Path(os.environ.get("BCEAD_DATA_MIRROR")
              or Path(__file__).resolve().parents[1].parent / "shared" / "data")
CASES = {"residual": ("residual", True), "none": ("none", False),
         "none-model-term": ("none", True), "klobuchar": ("klobuchar", True)}
"""Case -> (ReplayOptions.ionosphere, whether the model subtracts the file's Klobuchar term)."""
RUNS = (("l2", {}), ("bce", {}), ("bce-ad", {}), ("bce-ad+redundancy",
                                                   {"bce_ad": {"redundancy": "cluster"}}))


def replay_table(drive: int, variant: str, seed: int, ionosphere: str, folder: Path,
                 data: Path) -> tuple[pd.DataFrame, pd.DataFrame, float]:
    """The paper-model observation table of one replay, its labels and the generation time
    (``data``: the mirror's ``wvu-gnssdata`` folder)."""
    shared = data / "shared_data"
    stem = folder / f"replay_drive_{drive}_{variant}_{ionosphere}"
    t0 = time.perf_counter()
    replay_drive(reference=data / "truth" / f"drive_{drive}.xyz", nav_path=shared / "brdc.18n",
                 sp3_path=shared / "rapid.sp3",
                 dcb_paths=[shared / "p1c1_12.DCB", shared / "p1p2_12.DCB"],
                 out=Path(f"{stem}.19O"), labels=Path(f"{stem}_labels.parquet"),
                 variant=variant, seed=seed, gtsam_ss=Path(f"{stem}_w_ss.gtsam"),
                 options=ReplayOptions(ionosphere=ionosphere))
    seconds = time.perf_counter() - t0
    path = Path(f"{stem}_w_ss.gtsam")
    table = load_table(TableSource("gtsam", str(path),
                                   settings=ObservationSettings(nominal=tuple(NOMINAL))))
    return table, pd.read_parquet(f"{stem}_labels.parquet"), seconds


def iono_left(table: pd.DataFrame, labels: pd.DataFrame) -> dict:
    """rms (m) of the ionospheric error of the paper model: code I + K (the authors subtract the
    Klobuchar term K from the code too), phase K - I; I the replay's true delay, K the file's."""
    truth = labels[["tow", "sat", "iono"]].rename(columns={"iono": "iono_true"})
    rows = table[["tow", "sat", "iono"]].merge(truth, on=["tow", "sat"], how="inner")
    true, model = rows["iono_true"].to_numpy(), rows["iono"].to_numpy()
    return {"rows": len(rows), "code_rms_m": _rms(true + model),
            "phase_rms_m": _rms(model - true), "klobuchar_rms_m": _rms(model)}


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def run_estimators(table: pd.DataFrame, reference: pd.DataFrame, redundancy: bool) -> dict:
    """L2, BCE, BCE-AD (authors preset) and optionally BCE-AD + redundancy: errors and noise."""
    out = {}
    for name, extra in RUNS:
        if extra and not redundancy:
            continue
        settings = Settings.from_mapping({"preset": "authors", **extra})
        t0 = time.perf_counter()
        est = make(name.split("+")[0], settings).fit(table)
        seconds = time.perf_counter() - t0
        _, summary = evaluate_run(est.trajectory_, reference)
        meas = est.measurements_
        out[name] = {"median_m": summary["median"], "variance_m2": summary["variance"],
                     "max_m": summary["max"], "robust_iterations": len(est.history_) - 1,
                     "fit_s": seconds,
                     "phase_sigma_apriori_mm": 1e3 * float(meas["phase_sigma_apriori"].median()),
                     "phase_sigma_final_mm": 1e3 * float(meas["phase_sigma_final"].median()),
                     "code_sigma_final_m": float(meas["code_sigma_final"].median())}
        if name == "bce":
            out[name]["dominant_phase_sigma_mm"] = [dominant_phase_sigma(h)
                                                    for h in (est.history_[1], est.history_[-1])]
    return out


def dominant_phase_sigma(entry: dict) -> float:
    """Phase sigma (mm) of the cluster with the most members in one history entry."""
    k = int(np.argmax(entry["counts"]))
    return 1e3 * float(np.sqrt(entry["covariances"][k][1][1]))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drive", type=int, default=1)
    parser.add_argument("--variant", default="lq", choices=["lq", "hq"])
    parser.add_argument("--seed", type=int, default=10)
    parser.add_argument("--ionosphere", nargs="+", default=["residual", "none"],
                        choices=list(CASES))
    parser.add_argument("--no-redundancy", action="store_true",
                        help="skip BCE-AD with the redundancy correction")
    parser.add_argument("--mirror", type=Path, default=MIRROR,
                        help="data mirror (default $BCEAD_DATA_MIRROR, else ../shared/data)")
    parser.add_argument("--json", help="write the figures to this JSON file")
    args = parser.parse_args(argv)
    data = args.mirror / "wvu-gnssdata"
    reference = read_reference(data / "truth" / f"drive_{args.drive}.xyz")
    res: dict = {"drive": args.drive, "variant": args.variant, "seed": args.seed, "runs": {}}
    with tempfile.TemporaryDirectory(prefix="bcead-bce-vs-l2-") as tmp:
        for iono in args.ionosphere:
            option, model_term = CASES[iono]
            table, labels, gen_s = replay_table(args.drive, args.variant, args.seed, option,
                                                Path(tmp), data)
            if not model_term:
                table = table.assign(iono=0.0)
            entry = {"generate_s": gen_s, "measurements": len(table),
                     "iono_left": iono_left(table, labels),
                     "estimators": run_estimators(table, reference, not args.no_redundancy)}
            res["runs"][iono] = entry
            sys.stderr.write(f"{iono}: " + ", ".join(
                f"{k} {v['median_m']:.2f} m" for k, v in entry["estimators"].items()) + "\n")
    emit(res, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
