"""Which minimum a figure is: the final costs of a run and of its start variant.

A non-convex kernel (Geman-McClure, Tukey, Welsch, GNC, DCS, ...) reaches different local minima
from different starts. A variant whose settings overlay changes only the start (``start: wls``,
e.g. ``tukey@wls_start``) minimises the same cost as its plain run, so their final costs
(``summary.final_cost`` of ``bcead estimate --diagnostics``) say which of the two figures is the
lower minimum. ``results/summary_<target>/minima.csv``: ``dataset,estimator,variant,
estimator_cost,variant_cost,lower`` (``lower``: the run with the lower final cost, ``tie`` when
equal to 1e-9 relative).
"""

from __future__ import annotations

from collections.abc import Mapping

import pandas as pd

from bcead.variants import split_run

__all__ = ["COLUMNS", "START_KEYS", "minima_frame", "sentence"]

COLUMNS = ("dataset", "estimator", "variant", "estimator_cost", "variant_cost", "lower")
START_KEYS = frozenset({"start"})
"""Settings keys a variant may change and still minimise the same cost as its plain run."""


def minima_frame(costs: Mapping[tuple[str, str], float],
                 overlays: Mapping[tuple[str, str], Mapping]) -> pd.DataFrame:
    """One row per variant run that changes only :data:`START_KEYS` and whose plain run has a
    cost. ``costs``: ``(dataset, run) -> final cost``; ``overlays``: ``(dataset, variant name)
    -> its settings overlay``."""
    rows = []
    for (dataset, run), cost in costs.items():
        plain, variant = split_run(run)
        overlay = overlays.get((dataset, variant)) if variant else None
        if overlay is None or set(overlay) - START_KEYS or (dataset, plain) not in costs:
            continue
        base = costs[(dataset, plain)]
        close = abs(cost - base) <= 1e-9 * max(abs(cost), abs(base), 1.0)
        lower = "tie" if close else (run if cost < base else plain)
        rows.append((dataset, plain, run, base, cost, lower))
    return pd.DataFrame(rows, columns=list(COLUMNS))


def sentence(frame: pd.DataFrame) -> str:
    """Which minimum each pair's figures are, for the summary's note ('' without pairs)."""
    from bcead.report.tables import display_name

    if frame.empty:
        return ""
    parts = [f"{row.dataset}: {display_name(row.lower)}" if row.lower != "tie" else
             f"{row.dataset}: {display_name(row.estimator)} = {display_name(row.variant)}"
             for row in frame.itertuples()]
    return ("Start variants minimise the same cost as their plain run; the lower final cost "
            "(results/summary_*/minima.csv) is reached by " + "; ".join(parts) + ".")
