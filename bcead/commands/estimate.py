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
import logging
from pathlib import Path

from bcead.errors import InputError

log = logging.getLogger(__name__)

HELP = ("estimate a trajectory with one of the registry's estimators (l2, dcs, mm, bce, bce-ad, "
        "...; --list-estimators)")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Register the command's arguments."""
    from bcead.estimators.names import estimator_names

    names = estimator_names()
    parser.add_argument("table", type=Path, nargs="?",
                        help="observation table (Parquet, bcead.obs); required unless "
                             "--settings-reference, --list-estimators or --show-config")
    parser.add_argument("--estimator", type=_run_name, metavar="NAME",
                        help="one of: " + ", ".join(names) + "; or ESTIMATOR@VARIANT, a "
                             "variant of the --spec (bcead.variants); required unless "
                             "--settings-reference, --list-estimators or --show-config")
    parser.add_argument("--config", type=Path, help="settings YAML (bcead.settings); "
                                                     "default: the documented defaults")
    parser.add_argument("--spec", type=Path, help="dataset spec (YAML): its estimation "
                                                  "settings (instead of --config)")
    parser.add_argument("--overlay", type=Path, action="append", default=[],
                        help="settings YAML merged key by key over --spec / --config (e.g. "
                             "config/settings/bce_ad_residual_graph.yaml); repeatable, later "
                             "files win")
    parser.add_argument("--preset", help="named preset applied under --config (e.g. authors)")
    parser.add_argument("--seed", type=int, help="override the settings' seed")
    parser.add_argument("--out", type=Path, help="trajectory CSV: week,tow,x,y,z,clock (ECEF m), "
                        "lat_deg,lon_deg,height_m (WGS-84), sd_horizontal_m (bcead.runs)")
    parser.add_argument("--pos", type=Path, help="the trajectory also as an RTKLIB solution "
                        "file (.pos: lat/lon/height, Q, ns, sdn/sde/sdu, sdne/sdeu/sdun)")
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
    estimator_name = check_estimator(args.estimator, args.spec)
    settings = resolve_settings(args.config, args.preset, args.seed, args.spec, args.overlay,
                                args.estimator)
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
    estimator = make(estimator_name, settings).fit(table)
    write_outputs(estimator.result_, args)
    last = estimator.history_[-1]
    log.info("%s: %d robust iterations, %d of %d measurements down-weighted",
             args.estimator, last["iteration"], last["n_downweighted"],
             len(estimator.measurements_))
    return 0


def _run_name(text: str) -> str:
    """``--estimator``: a registry name (any spelling), or ESTIMATOR@VARIANT (argparse type);
    returned with the canonical estimator spelling."""
    from bcead.estimators.names import canonical, estimator_names
    from bcead.variants import SEPARATOR, split_run

    estimator, variant = split_run(text)
    names = estimator_names()
    if canonical(estimator) not in names:
        raise argparse.ArgumentTypeError(f"invalid choice {text!r} (choose from "
                                         f"{', '.join(names)}, or ESTIMATOR@VARIANT)")
    return canonical(estimator) + ("" if variant is None else SEPARATOR + variant)


def check_estimator(name: str | None, spec: Path | None) -> str | None:
    """The registry estimator of ``--estimator`` (a variant run needs ``--spec``)."""
    from bcead.variants import split_run

    if name is None:
        return None
    estimator, variant = split_run(name)
    if variant is not None and spec is None:
        raise InputError(None, f"argument --estimator: the variant run {name!r} needs --spec "
                               "(the dataset spec that defines the variant)")
    return estimator


def resolve_settings(config: Path | None, preset: str | None, seed: int | None,
                     spec: Path | None = None, overlays: list[Path] | tuple = (),
                     run: str | None = None):
    """Settings from the YAML file (or a dataset spec's, for its run ``run``: a variant's
    overlay merged over them), the ``overlays`` merged over them in order, an optional preset
    under them and an optional seed."""
    from bcead.fields import merge
    from bcead.settings import Settings

    mapping: dict = {}
    if spec is not None:
        from bcead.datasets import load_spec

        if config is not None:
            raise InputError(spec, "give --spec or --config, not both")
        dataset = load_spec(spec)
        mapping = (dataset.settings if run is None else dataset.run_settings(run, spec)
                   ).to_dict()
    if config is not None:
        mapping = _settings_file(config)
    for path in overlays:
        extra = _settings_file(path)
        if "preset" in extra:
            raise InputError(path, "an overlay cannot set 'preset' (give it with --preset or "
                                   "in the --config file)")
        Settings.from_mapping(extra, path)  # its keys checked against its own file
        mapping = merge(mapping, extra)
    if preset is not None:
        if "preset" in mapping and mapping["preset"] != preset:
            raise InputError(config, f"preset '{mapping['preset']}' in the file conflicts with "
                                     f"--preset {preset}")
        mapping = {**mapping, "preset": preset}
    if seed is not None:
        mapping = {**mapping, "seed": seed}
    return Settings.from_mapping(mapping, config)


def _settings_file(path: Path) -> dict:
    """The mapping of a settings YAML file (read by :func:`bcead.settings.settings_mapping`, as
    :func:`bcead.settings.load_settings` reads it; empty file: {})."""
    from bcead.settings import settings_mapping

    try:
        return settings_mapping(path)
    except OSError as exc:
        raise InputError(path, f"cannot read the settings file ({exc.strerror})") from None


def write_outputs(result, args: argparse.Namespace) -> None:
    """The run files the flags ask for (:mod:`bcead.runs`)."""
    from bcead import runs

    solution = result.solution()
    runs.write_trajectory(solution, args.out)
    if args.pos is not None:
        runs.write_pos(solution, args.pos, comments=(
            "program   : bcead", f"inp file  : {Path(args.table).name}",
            f"estimator : {result.estimator}",
            "sd        : the marginal posterior covariance of each epoch's position"))
    if args.diagnostics is not None:
        runs.write_diagnostics(args.diagnostics, result.diagnostics(args.table))
    if args.measurements is not None:
        runs.write_measurements(result.measurements, args.measurements)
    if args.timings is not None:
        runs.write_timings(args.timings, result.timings())
