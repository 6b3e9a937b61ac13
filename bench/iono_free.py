"""The ionosphere-free combination against L1 + Klobuchar, on dual-frequency replays.

Replays the WVU geometry of 2018-12-21 (broadcast ``brdc.18n`` as the receiver's ephemeris,
``rapid.sp3`` as the satellites' truth, the CODE P1-C1 / P1-P2 DCBs as their true biases) with
``bcead simulate --dual-frequency`` for two receivers, builds each file's table twice
(``table.iono: klobuchar``, L1 C/A with the broadcast model; ``iono_free``, P1 / P2), and scores
the per-epoch SPP (RTKLIB ``pntpos`` weighting and validation, :mod:`bcead.model.spp`) and the
``l2`` batch estimator (code and phase, float ambiguities) against the truth:

- ``station``: a receiver at rest at the authors' nominal point, 2 h at 30 s (``hq`` tracking);
- ``drive_1``: the reference trajectory of WVU drive 1 (``hq`` tracking, 10 Hz).

The replay's ionosphere is the broadcast Klobuchar delay times ``1 + r`` (its residual model,
docs/replay.md), so the L1 user keeps ``r`` of it; the combination removes all of it at 2.98
times the code noise. Reported per case and table: matched epochs, horizontal median / RMSE /
95th percentile / max (m).

    python -m bench.iono_free --mirror ../shared/data [--cases station drive_1] [--json FILE]
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from bcead.estimators import make
from bcead.evaluate.rsos import evaluate_run
from bcead.files.atomic import write_text
from bcead.ingest import TableSource, load_table
from bcead.io.truth import read_reference
from bcead.model.settings import ObservationSettings
from bcead.model.spp import solve_spp
from bcead.replay.drive import replay_drive
from bcead.replay.scenario import NOMINAL, ReplayOptions
from bcead.settings import Settings
from bench.timing import emit

SHARED = "wvu-gnssdata/shared_data"
STATION_SPAN = (498000.0, 505200.0, 30.0)
"""First and last second of week and interval of the static station (2 h at 30 s)."""


def station_reference(path: Path) -> Path:
    """A constant ``sow X Y Z`` reference at the nominal point over :data:`STATION_SPAN`."""
    tow = np.arange(*STATION_SPAN)
    write_text(path, "".join(f"{t:.5f} {NOMINAL[0]:.4f} {NOMINAL[1]:.4f} {NOMINAL[2]:.4f}\n"
                             for t in tow))
    return path


def simulate(case: str, mirror: Path, folder: Path) -> tuple[Path, Path]:
    """The dual-frequency RINEX file of ``case`` and its reference."""
    shared = mirror / SHARED
    reference = (station_reference(folder / "station.xyz") if case == "station"
                 else mirror / "wvu-gnssdata" / "truth" / f"{case}.xyz")
    out = folder / f"{case}.obs"
    replay_drive(reference=reference, nav_path=shared / "brdc.18n", out=out,
                 sp3_path=shared / "rapid.sp3",
                 dcb_paths=(shared / "p1c1_12.DCB", shared / "p1p2_12.DCB"), variant="hq",
                 seed=1, options=ReplayOptions(dual_frequency=True))
    return out, reference


def score(trajectory, reference) -> dict:
    """Matched epochs and the horizontal statistics of one trajectory."""
    _, summary = evaluate_run(trajectory, reference)
    return {k: summary[k] for k in ("n_matched", "median", "rmse", "p95", "max")}


def run_case(case: str, mirror: Path, folder: Path) -> dict:
    obs, reference_path = simulate(case, mirror, folder)
    reference = read_reference(reference_path)
    shared = mirror / SHARED
    out = {}
    for iono in ("klobuchar", "iono_free"):
        table = load_table(TableSource(
            "rinex", str(obs), nav=str(shared / "brdc.18n"),
            dcb=(str(shared / "p1c1_12.DCB"), str(shared / "p1p2_12.DCB")),
            settings=ObservationSettings(iono=iono)))
        l2 = make("l2", Settings()).fit(table).trajectory_
        out[iono] = {"measurements": len(table), "spp": score(solve_spp(table), reference),
                     "l2": score(l2, reference)}
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mirror", type=Path, default=Path("../shared/data"))
    parser.add_argument("--cases", nargs="+", default=["station", "drive_1"],
                        choices=["station", "drive_1", "drive_2", "drive_3"])
    parser.add_argument("--json", type=Path, help="write the results here")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        results = {case: run_case(case, args.mirror, Path(tmp)) for case in args.cases}
    emit(results, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
