"""``bcead estimate``: run one estimator of the registry (:data:`bcead.estimators.ESTIMATORS`,
``--list-estimators``) on an observation table.

Outputs are deterministic text (fixed float formatting, sorted keys) written atomically: the
same table, settings and seed give byte-identical files. Wall times are not deterministic, so they
go to the separate ``--timings`` file only.

Examples
--------
    bcead estimate table.parquet --estimator bce-ad --out traj.csv --diagnostics diag.json
    bcead estimate drive_1_lq.parquet --estimator bce --preset authors --out bce.csv \\
        --measurements bce.measurements.parquet
    bcead estimate table.parquet --estimator dcs --config settings.yaml --show-config
    bcead estimate table.parquet --estimator bce --spec resources/specs/demo_paper.yaml \
        --out bce.csv
"""

from __future__ import annotations

import argparse
import json
import logging
import math
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.errors import InputError
from bcead.files.atomic import atomic_path, write_text

log = logging.getLogger(__name__)

HELP = ("estimate a trajectory with one of the registry's estimators (l2, dcs, mm, bce, bce-ad, "
        "...; --list-estimators)")
SIGNIFICANT = 10
"""Significant digits of every float in the JSON diagnostics."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the command's arguments."""
    from bcead.estimators.names import canonical, estimator_names

    names = estimator_names()
    parser.add_argument("table", type=Path, nargs="?",
                        help="observation table (Parquet, bcead.obs); required unless "
                             "--settings-reference, --list-estimators or --show-config")
    parser.add_argument("--estimator", type=canonical, choices=names, metavar="NAME",
                        help="one of: " + ", ".join(names) + "; required unless "
                             "--settings-reference, --list-estimators or --show-config")
    parser.add_argument("--config", type=Path, help="settings YAML (bcead.settings); "
                                                     "default: the documented defaults")
    parser.add_argument("--spec", type=Path, help="dataset spec (YAML): its estimation "
                                                  "settings (instead of --config)")
    parser.add_argument("--preset", help="named preset applied under --config (e.g. authors)")
    parser.add_argument("--seed", type=int, help="override the settings' seed")
    parser.add_argument("--out", type=Path, help="trajectory CSV: week,tow,x,y,z,clock (ECEF m)")
    parser.add_argument("--diagnostics", type=Path, help="per-iteration diagnostics (JSON)")
    parser.add_argument("--measurements", type=Path,
                        help="per-measurement residuals, labels, sigmas (Parquet)")
    parser.add_argument("--timings", type=Path, help="wall time per stage and iteration, and "
                        "each iteration's wall and CPU time per finer stage (JSON)")
    parser.add_argument("--show-config", action="store_true",
                        help="print the resolved settings as YAML and exit")
    parser.add_argument("--settings-reference", action="store_true",
                        help="print the Markdown reference of every setting and exit")
    parser.add_argument("--list-estimators", action="store_true",
                        help="print the Markdown table of the estimators and exit")


def run(args: argparse.Namespace) -> int:
    """Resolve the settings, fit the estimator, write the requested outputs."""
    if args.settings_reference:
        from bcead.settings import settings_table

        print(settings_table())
        return 0
    if args.list_estimators:
        from bcead.estimators import registry_table

        print(registry_table(), end="")
        return 0
    settings = resolve_settings(args.config, args.preset, args.seed, args.spec)
    if args.show_config:
        import yaml

        print(yaml.safe_dump(settings.to_dict(), sort_keys=True), end="")
        return 0
    for value, what in ((args.table, "the observation table (first argument)"),
                        (args.estimator, "--estimator"), (args.out, "--out (the trajectory CSV)")):
        if value is None:
            raise InputError(None, f"{what} is required")
    from bcead.estimators import make
    from bcead.obs import read_table

    table = read_table(args.table)
    estimator = make(args.estimator, settings).fit(table)
    write_trajectory(estimator.trajectory_, args.out)
    if args.diagnostics is not None:
        write_text(args.diagnostics, diagnostics_json(estimator, args.table))
    if args.measurements is not None:
        write_measurements(estimator.measurements_, args.measurements)
    if args.timings is not None:
        times = [{"iteration": h["iteration"], **h["time_s"], "profile_s": h.get("profile_s", {})}
                 for h in estimator.history_]
        write_text(args.timings, json.dumps({"estimator": args.estimator, "iterations": times},
                                            indent=1, sort_keys=True) + "\n")
    last = estimator.history_[-1]
    log.info("%s: %d robust iterations, %d of %d measurements down-weighted",
             args.estimator, last["iteration"], last["n_downweighted"],
             len(estimator.measurements_))
    return 0


def resolve_settings(config: Path | None, preset: str | None, seed: int | None,
                     spec: Path | None = None):
    """Settings from the YAML file (or a dataset spec's), an optional preset under it and an
    optional seed."""
    import yaml

    from bcead.settings import Settings

    mapping: dict = {}
    if spec is not None:
        from bcead.datasets import load_spec

        if config is not None:
            raise InputError(spec, "give --spec or --config, not both")
        mapping = load_spec(spec).settings.to_dict()
    if config is not None:
        try:
            mapping = yaml.safe_load(config.read_text(encoding="utf-8")) or {}
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            raise InputError(config, "not valid YAML",
                             None if mark is None else mark.line + 1) from None
        if not isinstance(mapping, dict):
            raise InputError(config, "settings must be a mapping of sections")
    if preset is not None:
        if "preset" in mapping and mapping["preset"] != preset:
            raise InputError(config, f"preset '{mapping['preset']}' in the file conflicts with "
                                     f"--preset {preset}")
        mapping = {**mapping, "preset": preset}
    if seed is not None:
        mapping = {**mapping, "seed": seed}
    return Settings.from_mapping(mapping, config)


def write_trajectory(trajectory: pd.DataFrame, path: Path) -> None:
    """CSV with fixed formatting: tow 6 decimals (s), x y z clock 4 decimals (m)."""
    text = pd.DataFrame({
        "week": trajectory["week"].astype(np.int64).astype(str),
        "tow": [f"{v:.6f}" for v in trajectory["tow"]],
        **{c: [f"{v:.4f}" for v in trajectory[c]] for c in ("x", "y", "z", "clock")}})
    with atomic_path(path) as tmp:
        text.to_csv(tmp, index=False, lineterminator="\n")


def write_measurements(measurements: pd.DataFrame, path: Path) -> None:
    """Parquet of the per-measurement results (deterministic writer settings)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrow = pa.Table.from_pandas(measurements, preserve_index=False)
    with atomic_path(path) as tmp:
        pq.write_table(arrow.replace_schema_metadata({}), tmp, compression="zstd")


def diagnostics_json(estimator, table_path: Path) -> str:
    """The run's settings, layout and per-iteration history (no wall times)."""
    lay = estimator.problem_.layout
    history = [{k: v for k, v in h.items() if k not in ("time_s", "profile_s")}
               for h in estimator.history_]
    flags = estimator.measurements_["downweighted"]
    doc = {
        "estimator": estimator.name, "table": Path(table_path).name,
        "settings": estimator.settings_.to_dict(),
        "layout": {"n_measurements": lay.n_meas, "n_epochs": lay.n_epochs,
                   "n_ambiguities": lay.n_amb, "observables": lay.dim,
                   "systems": list(lay.systems), "state": list(lay.state_names)},
        "motion": estimator.problem_.motion_summary(estimator.solution_.x),
        "history": history,
        "summary": {"robust_iterations": history[-1]["iteration"],
                    "final_cost": history[-1]["cost"], "n_downweighted": int(flags.sum())},
    }
    return json.dumps(_clean(doc), indent=1, sort_keys=True) + "\n"


def _clean(value):
    """JSON-ready: numpy -> Python, floats to SIGNIFICANT digits, NaN/inf -> None."""
    if isinstance(value, dict):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [_clean(v) for v in value]
    if isinstance(value, np.bool_ | bool):
        return bool(value)
    if isinstance(value, np.integer | int):
        return int(value)
    if isinstance(value, np.floating | float):
        v = float(value)
        return float(f"{v:.{SIGNIFICANT}g}") if math.isfinite(v) else None
    return value
