"""The generated parts of docs/real_data.md: every number in it comes from the committed results
of the ``real`` target.

- ``recordings``: epochs matched to the reference and code measurements per recording
  (``results/real/<dataset>/stats_extra_<dataset>.csv``, ``code_errors_<dataset>.csv``);
- ``code-errors``: the code errors at the reference (``code_errors_<dataset>.csv``,
  :mod:`bcead.evaluate.code_errors`), all rows and the extreme C/N0 and elevation bins;
- ``estimators``, ``findings``: the README's real-data table and what its bootstrap tables
  resolve (:func:`bcead.docs.readme.real_table`, :func:`~bcead.docs.readme.real_findings`);
- ``settings``: the settings variants (``summary_real.csv``, ``_diff.csv``);
- ``cn0-model``: the C/N0 weighting's formula with its default anchors (settings, not results).

A part whose source is not committed yet says so and names the command that makes it; a test
compares the committed file with what this module writes::

    python -m bcead.docs --write    # every generated file, after regenerating results/
    python -m bcead.docs.real_data --check    # exit 1 if docs/real_data.md is out of date
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pandas as pd

from bcead.docs import generated
from bcead.docs.readme import (
    ROOT,
    load_summary,
    real_findings,
    real_table,
    splice_blocks,
)
from bcead.evaluate.stats import STATISTIC_UNITS
from bcead.report import claims as claims_module
from bcead.report.claims import load_claims
from bcead.report.tables import ROW_LABELS, display_name, format_value
from bcead.settings import NoiseSettings

REAL_DATA = Path("docs") / "real_data.md"
COMMAND = "python -m bcead.docs --write"
"""What the doc's not-generated lines and markers name: every generated file at once (the
results it reads feed the README too)."""

RECORDINGS = {"smartloc_berlin_pp_part1": "receiver", "smartloc_rtk_berlin_pp_part1": "rtk"}
"""The two preprocessings of part 1 (random-walk datasets), as columns of the doc's tables."""

CODE_ERROR_ROWS = (
    ("ALL", ("n_measurements", "bias", "median", "robust_std", "p95_abs", "large_share",
             "persistent_std", "fast_std", "satellite_bias_std", "auc_cn0", "auc_elevation")),
    ("C/N0 >=45", ("share", "bias", "median", "robust_std")),
    ("C/N0 <30", ("share", "bias", "median", "robust_std")),
    ("EL >=45", ("share", "bias", "median", "robust_std")),
    ("EL <10", ("share", "bias", "median", "robust_std")),
)
"""``(group column of code_errors_<dataset>.csv, statistics)`` shown in the doc, in order."""

NOT_YET = "Not generated yet: `{path}` is not committed; `snakemake --cores 2 real`, then `{cmd}`."


def _run_file(root: Path, kind: str, dataset: str) -> Path:
    return root / "results" / "real" / dataset / f"{kind}_{dataset}.csv"


def _missing(root: Path, kind: str) -> str | None:
    """The not-generated line of the first recording without a ``kind`` file (None: all there)."""
    for d in RECORDINGS:
        path = _run_file(root, kind, d)
        if not path.is_file():
            return NOT_YET.format(path=path.relative_to(root).as_posix(), cmd=COMMAND)
    return None


def _code_errors(root: Path, dataset: str) -> pd.DataFrame:
    return pd.read_csv(_run_file(root, "code_errors", dataset)).set_index("statistic")


def recordings_sentence(root: Path = ROOT) -> str:
    """How many epochs each recording's runs match to the reference, and how many code
    measurements the code-error table counts."""
    missing = _missing(root, "stats_extra") or _missing(root, "code_errors")
    if missing:
        return missing
    parts = []
    for d, label in RECORDINGS.items():
        epochs = pd.read_csv(_run_file(root, "stats_extra", d)).set_index("statistic")
        matched = epochs.at["n_matched", "l2"]
        measured = _code_errors(root, d).at["n_measurements", "ALL"]
        parts.append(f"{label}: {format_value(matched, 'n_matched', 0)} epochs, "
                     f"{format_value(measured, 'n_measurements', 0)} code measurements")
    return ("Epochs matched to the reference and pseudoranges in the code-error table "
            "(`results/real/<dataset>/stats_extra_<dataset>.csv`, `code_errors_<dataset>.csv`): "
            + "; ".join(parts) + ".")


def code_error_table(root: Path = ROOT) -> str:
    """The code errors at the reference of both preprocessings (groups x statistics as rows)."""
    missing = _missing(root, "code_errors")
    if missing:
        return missing
    tables = {label: _code_errors(root, d) for d, label in RECORDINGS.items()}
    lines = ["| group | statistic | " + " | ".join(tables) + " |",
             "|---|---|" + "---:|" * len(tables)]
    for group, statistics in CODE_ERROR_ROWS:
        for s in statistics:
            unit = STATISTIC_UNITS.get(s, "-")
            label = ROW_LABELS.get(s, s) + ("" if unit == "-" else f" ({unit})")
            cells = [format_value(float(t.at[s, group]), s, 2) or "-" for t in tables.values()]
            lines.append(f"| {group} | {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


SETTING_ROWS = {"": "C/N0 weighting (the datasets')",
                "elevation": "elevation weighting 1/sin(e) (`@elevation`)",
                "cn0_mask_35": "C/N0 weighting, mask 35 dB-Hz (`@cn0_mask_35`)"}
"""The settings variants of the real target compared in docs/real_data.md."""
SETTING_ESTIMATORS = ("l2", "dcs", "bce-ad")


def settings_table(root: Path = ROOT) -> str:
    """Median / RMSE / max of L2, DCS and BCE-AD under each settings variant of the real
    random-walk datasets (committed ``results/summary_real.csv``), and each variant's paired
    difference to the plain run (``_diff.csv``)."""
    summary = load_summary(root, "real")
    runs = [f"{e}@{v}" if v else e for v in SETTING_ROWS for e in SETTING_ESTIMATORS]
    missing = [r for r in runs if r not in summary.columns]
    if missing:
        return (f"Not generated yet: `results/summary_real.csv` has no runs {missing}; "
                f"`snakemake --cores 2 real`, then `{COMMAND}`.")
    lines = ["| variant | data | " + " | ".join(display_name(e) for e in SETTING_ESTIMATORS)
             + " |", "|---|---|" + "---|" * len(SETTING_ESTIMATORS)]
    for variant, label in SETTING_ROWS.items():
        for d, data in RECORDINGS.items():
            cells = [" / ".join(f"{summary.loc[(d, s), f'{e}@{variant}' if variant else e]:.{k}f}"
                                for s, k in (("median", 2), ("rmse", 2), ("max", 1)))
                     for e in SETTING_ESTIMATORS]
            lines.append(f"| {label} | {data} | " + " | ".join(cells) + " |")
    claims = load_claims(root, "real")
    if claims is None:
        return "\n".join(lines)
    effects = claims_module.variant_table(claims, dict(RECORDINGS))
    return "\n".join(lines) + "\n\nEach variant minus the plain (C/N0-weighted) run, paired:\n\n" \
        + effects


def cn0_model_sentence() -> str:
    """The C/N0 weighting's variance with the defaults it is anchored at (not results: the
    settings of :class:`~bcead.settings.NoiseSettings`, which the real datasets keep)."""
    noise = NoiseSettings()
    return (f"The C/N0 weighting (`noise.weighting: cn0`) gives a pseudorange the variance "
            f"({math.sqrt(noise.code_var_m2):g} m)^2 x 10^(({noise.cn0_ref_dbhz:g} - C/N0) / 10) "
            f"(the defaults `noise.code_var_m2`, `noise.cn0_ref_dbhz`):")


def blocks(root: Path = ROOT) -> dict[str, str]:
    """Every generated part of docs/real_data.md, by marker name."""
    return {"recordings": recordings_sentence(root), "code-errors": code_error_table(root),
            "estimators": real_table(root, COMMAND), "findings": real_findings(root, COMMAND),
            "cn0-model": cn0_model_sentence(), "settings": settings_table(root)}


def real_data_text(current: str, root: Path = ROOT) -> str:
    """docs/real_data.md with every generated part replaced."""
    return splice_blocks(current, blocks(root), REAL_DATA, COMMAND)


def main(argv: list[str] | None = None) -> int:
    return generated.main(argv, __doc__.split("\n")[0],
                          lambda root: {REAL_DATA: lambda text: real_data_text(text, root)},
                          ROOT, COMMAND)


if __name__ == "__main__":
    sys.exit(main())
