"""Which features BCE-AD clustered on in each robust iteration (the paper's feature tables).

Rows are the candidate features (rho, Phi, El., Az., SS.), columns the robust iterations ``it0``,
``it1``, ... (``it0`` is the first clustering, after the initial L2 solve). Every feature's cell
has one of three states (:data:`STATES`): chosen by MCFS (``Y``), forced in by
``bce_ad.keep_residuals`` although MCFS did not choose it (``(Y)``), or not used (``-``). Below
them, where the diagnostics hold them, the control columns (:data:`CONTROLS`: noise, a random
constant per satellite), state ``control``: scored beside the features, never used. The
Markdown and LaTeX tables keep the paper's look (used cells green, forced ones pale and in
brackets), give the MCFS score of every feature, control and iteration below, and state the
number of robust iterations and the stopping rule. Written as CSV (the states), Markdown, LaTeX
and a figure (with the scores in its cells).

Diagnostics written before the three states existed (``selected`` only) are read as all
``mcfs``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure

from bcead.errors import InputError
from bcead.files.atomic import write_text
from bcead.report.figures import fit_title, new_figure, styled
from bcead.report.tables import latex_escape

__all__ = ["CONTROLS", "CONTROL_LABELS", "FEATURES", "FEATURE_LABELS", "STATES", "FeatureReport",
           "canonical_feature", "feature_figure", "feature_table", "report_from_diagnostics",
           "selections_from_diagnostics", "table_from_diagnostics", "to_csv", "to_latex",
           "to_markdown", "write_all"]

FEATURES = ("rho", "phi", "elevation", "azimuth", "snr")
"""Candidate features of BCE-AD, in the paper's row order."""

FEATURE_LABELS = {"rho": "rho", "phi": "Phi", "elevation": "El.", "azimuth": "Az.", "snr": "SS."}
"""How the paper labels them."""

CONTROLS = ("noise", "satellite")
"""BCE-AD's control columns (bcead.estimators.bce_ad.CONTROL_FEATURES), scored, never used."""

CONTROL_LABELS = {"noise": "Noise (ctrl)", "satellite": "Sat. const. (ctrl)"}
"""Their row labels."""

STATES = ("mcfs", "forced", "unused", "control")
"""Cell states: chosen by MCFS, forced in by keep_residuals, not used; a control column's."""

_MARKS = {"mcfs": "Y", "forced": "(Y)", "unused": "-", "control": "ctrl"}
_LATEX = {"mcfs": r"\cellcolor{green!25}Y", "forced": r"\cellcolor{green!8}(Y)",
          "unused": "--", "control": r"\textit{ctrl}"}
_CODES = {"unused": 0, "control": 0, "forced": 1, "mcfs": 2}

_ALIASES = {
    "rho": "rho", "range": "rho", "pseudorange": "rho", "res_range": "rho", "residual_range": "rho",
    "code": "rho", "phi": "phi", "phase": "phi", "res_phase": "phi", "residual_phase": "phi",
    "carrier": "phi", "el": "elevation", "el.": "elevation", "elev": "elevation",
    "elevation": "elevation", "az": "azimuth", "az.": "azimuth", "azimuth": "azimuth",
    "ss": "snr", "ss.": "snr", "snr": "snr", "cn0": "snr", "c/n0": "snr", "signal_strength": "snr",
    "s1": "snr",
}


def canonical_feature(name: str) -> str:
    """Map a feature name as an estimator may spell it to one of :data:`FEATURES`."""
    key = str(name).strip().lower()
    if key not in _ALIASES:
        raise InputError(None, f"unknown feature name {name!r}; expected one of "
                               f"{sorted(set(_ALIASES))}")
    return _ALIASES[key]


def _states(selection: Iterable[str] | Mapping[str, str]) -> dict[str, str]:
    """Canonical feature -> state of one iteration (an iterable means all ``mcfs``)."""
    pairs = selection.items() if isinstance(selection, Mapping) else \
        ((name, "mcfs") for name in selection)
    out = {}
    for name, state in pairs:
        if state not in STATES:
            raise InputError(None, f"feature {name!r}: unknown state {state!r}, expected one "
                                   f"of {list(STATES)}")
        out[canonical_feature(name)] = state
    return out


def feature_table(selections: Sequence[Iterable[str] | Mapping[str, str]],
                  features: Sequence[str] = FEATURES) -> pd.DataFrame:
    """Table of feature states per iteration.

    Parameters
    ----------
    selections : sequence
        Per robust iteration, in order: a mapping feature name -> state (:data:`STATES`), or
        the names of the features used (read as ``mcfs``). Features not named are ``unused``.
    features : sequence of str
        Candidate features (rows), canonical names.

    Returns
    -------
    pandas.DataFrame
        Index: the paper's labels of ``features``; columns ``it0 .. it{n-1}``; state strings.
    """
    states = [_states(sel) for sel in selections]
    unknown = set().union(*states) - set(features) if states else set()
    if unknown:
        raise InputError(None, f"selected features {sorted(unknown)} are not among the "
                               f"candidates {list(features)}")
    data = {f"it{i}": [st.get(f, "unused") for f in features] for i, st in enumerate(states)}
    index = [FEATURE_LABELS.get(f, f) for f in features]
    return pd.DataFrame(data, index=index, dtype=object).rename_axis("feature")


class FeatureReport:
    """The states, the MCFS scores (same shape, NaN where a feature was absent) and the run's
    iteration count and stopping rule (one sentence, ``note``)."""

    def __init__(self, states: pd.DataFrame, scores: pd.DataFrame, note: str = ""):
        self.states, self.scores, self.note = states, scores, note


def _robust_history(diagnostics: object, source: object) -> list[dict]:
    history = diagnostics.get("history") if isinstance(diagnostics, dict) else diagnostics
    if not isinstance(history, list):
        raise InputError(source, "diagnostics have no per-iteration 'history' list")
    robust = [h for h in history if isinstance(h, dict) and int(h.get("iteration", 0)) >= 1]
    if not robust or any(not isinstance(h.get("selected"), list) for h in robust):
        raise InputError(source, "diagnostics hold no MCFS feature selection per robust "
                                 "iteration ('selected'); is this a bce-ad run?")
    return robust


def selections_from_diagnostics(diagnostics: object, source: object = None
                                ) -> list[dict[str, str]]:
    """The feature states of each robust iteration, from ``bcead estimate`` diagnostics.

    Accepts the diagnostics mapping (with its per-iteration ``history``) or the history list.
    Entry 0 is the l2 solve; entry k >= 1 holds the features whose clustering gave the model of
    robust solve k, so the paper's ``it0`` is entry 1. Uses ``feature_states`` where present,
    else ``selected`` (all ``mcfs``).
    """
    out = []
    for h in _robust_history(diagnostics, source):
        states = h.get("feature_states")
        if isinstance(states, dict):
            out.append({str(k): str(v) for k, v in states.items()})
        else:
            out.append({str(name): "mcfs" for name in h["selected"]})
    return out


def table_from_diagnostics(diagnostics: object, source: object = None) -> pd.DataFrame:
    """:func:`feature_table` of the feature states in ``bcead estimate`` diagnostics."""
    return feature_table(selections_from_diagnostics(diagnostics, source))


def report_from_diagnostics(diagnostics: object, source: object = None) -> FeatureReport:
    """States, MCFS scores and the iteration note of ``bcead estimate`` diagnostics; the
    control columns' scores (history key ``control_scores``), where recorded, as rows of
    state ``control`` below the features."""
    robust = _robust_history(diagnostics, source)
    states = table_from_diagnostics(diagnostics, source)
    controls = [c for c in CONTROLS if any(c in (h.get("control_scores") or {}) for h in robust)]
    for name in controls:
        states.loc[CONTROL_LABELS[name]] = "control"
    scores = pd.DataFrame(np.nan, index=states.index, columns=states.columns)
    for column, h in zip(states.columns, robust, strict=True):
        for name, score in zip(h.get("features") or [], h.get("scores") or [], strict=False):
            if score is not None:
                scores.loc[FEATURE_LABELS[canonical_feature(name)], column] = float(score)
        for name, score in (h.get("control_scores") or {}).items():
            if name in CONTROL_LABELS and score is not None:
                scores.loc[CONTROL_LABELS[name], column] = float(score)
    note = _note(diagnostics, len(robust))
    if controls:
        note += (" Controls: " + " and ".join(CONTROL_LABELS[c] for c in controls) + " are "
                 "columns without any error information (i.i.d. noise; a random constant per "
                 "satellite), never clustered on, scored by the same eigenvectors beside the "
                 "features; a feature scoring no higher than the satellite constant is chosen "
                 "for how it labels the satellite tracks.")
    return FeatureReport(states, scores, note)


def _note(diagnostics: object, n: int) -> str:
    """'BCE-AD ran n robust iterations after L2 (stopping ... on the ... cost).'"""
    text = f"BCE-AD ran {n} robust iteration{'s' if n != 1 else ''} after L2"
    settings = diagnostics.get("settings") if isinstance(diagnostics, dict) else None
    if isinstance(settings, dict):
        bce, ad = settings.get("bce", {}), settings.get("bce_ad", {})
        rule = ad.get("stopping") or bce.get("stopping")
        cost = ad.get("cost") or bce.get("cost")
        limit = bce.get("max_iterations")
        if rule and cost:
            text += f" (stopping rule '{rule}' on the '{cost}' cost, at most {limit})"
        graph = (ad.get("mcfs") or {}).get("graph")
        if graph == "residuals":
            text += ("; MCFS's graph from the residuals alone (bce_ad.mcfs.graph: residuals): "
                     "the residuals are not scored and always clustered on")
    return text + "."


def to_csv(table: pd.DataFrame) -> str:
    """CSV text: ``feature, it0, it1, ...`` with the state of every cell."""
    lines = [",".join(["feature", *table.columns])]
    for label, row in table.iterrows():
        lines.append(",".join([str(label), *(str(v) for v in row)]))
    return "\n".join(lines) + "\n"


def _score_text(value: float) -> str:
    return "" if not np.isfinite(value) else f"{value:.2f}"


def to_markdown(table: pd.DataFrame, *, title: str, scores: pd.DataFrame | None = None,
                note: str = "") -> str:
    """Markdown text: ``Y`` chosen by MCFS, ``(Y)`` forced, ``-`` unused; the scores below."""
    head = ["| feature | " + " | ".join(table.columns) + " |",
            "|---|" + ":---:|" * len(table.columns)]
    lines = [f"# {title}", "", *head]
    for label, row in table.iterrows():
        lines.append(f"| {label} | " + " | ".join(_MARKS[v] for v in row) + " |")
    lines += ["", "Y: chosen by MCFS in that robust iteration; (Y): not chosen, clustered on "
                  "because bce_ad.keep_residuals keeps the residuals; -: not used; ctrl: a "
                  "control column, scored only (it0: first clustering after L2)."]
    if note:
        lines += ["", note]
    if scores is not None:
        lines += ["", "MCFS scores (max over the cluster eigenvectors of |LARS coefficient|):",
                  "", *head]
        for label, row in scores.iterrows():
            lines.append(f"| {label} | " + " | ".join(_score_text(v) for v in row) + " |")
    return "\n".join(lines) + "\n"


def to_latex(table: pd.DataFrame, *, caption: str, label: str,
             scores: pd.DataFrame | None = None) -> str:
    """LaTeX table: MCFS cells green, forced cells pale green ``(Y)`` (needs booktabs and
    ``\\usepackage[table]{xcolor}``); the scores, if given, as a second block of rows."""
    labels = {"rho": r"$\rho$", "Phi": r"$\Phi$"}
    lines = [r"% generated by bcead; needs \usepackage{booktabs} and \usepackage[table]{xcolor}",
             r"\begin{table}[t]", r"\centering", rf"\caption{{{latex_escape(caption)}}}",
             rf"\label{{{label}}}", r"\begin{tabular}{l" + "c" * len(table.columns) + "}",
             r"\toprule", " & ".join(["", *table.columns]) + r" \\", r"\midrule"]
    for name, row in table.iterrows():
        cells = [_LATEX[v] for v in row]
        lines.append(" & ".join([labels.get(str(name), latex_escape(str(name))), *cells]) + r" \\")
    if scores is not None:
        lines.append(r"\midrule")
        lines.append(rf"\multicolumn{{{len(table.columns) + 1}}}{{l}}{{MCFS score}} \\")
        for name, row in scores.iterrows():
            cells = [_score_text(v) for v in row]
            lines.append(" & ".join([labels.get(str(name), latex_escape(str(name))), *cells])
                         + r" \\")
    lines += [r"\bottomrule", r"\end{tabular}", r"\end{table}"]
    return "\n".join(lines) + "\n"


@styled
def feature_figure(table: pd.DataFrame, *, title: str, scores: pd.DataFrame | None = None
                   ) -> tuple[Figure, pd.DataFrame]:
    """Grid of MCFS (green), forced (pale green) and unused (grey) cells, the score written in
    each cell; the figure and the plotted data (feature, iteration, state, code, score)."""
    codes = table.map(_CODES.get).to_numpy(dtype=float)
    fig = new_figure(max(1.6 + 0.5 * codes.shape[1], 4.5), 2.9)
    ax = fig.add_subplot()
    ax.imshow(codes, cmap=ListedColormap(["#f2f2f2", "#c7e9c0", "#2ca02c"]), vmin=0, vmax=2,
              aspect="auto")
    if scores is not None:
        for (r, c), value in np.ndenumerate(scores.to_numpy(dtype=float)):
            if np.isfinite(value):
                ax.text(c, r, f"{value:.2f}", ha="center", va="center", fontsize=6,
                        color="white" if codes[r, c] == 2 else "0.2")
    ax.set_xticks(np.arange(codes.shape[1]), list(table.columns))
    ax.set_yticks(np.arange(codes.shape[0]), list(table.index))
    ax.set_xticks(np.arange(codes.shape[1] + 1) - 0.5, minor=True)
    ax.set_yticks(np.arange(codes.shape[0] + 1) - 0.5, minor=True)
    ax.grid(which="minor", color="white", linewidth=2)
    ax.grid(which="major", visible=False)
    ax.tick_params(which="minor", length=0)
    ax.set_xlabel("robust iteration (dark: MCFS, pale: forced, grey: unused)")
    ax.set_title(fit_title(fig, title))
    long = table.reset_index().melt(id_vars="feature", var_name="iteration", value_name="state")
    long["code"] = long["state"].map(_CODES).astype(int)
    long["score"] = np.nan if scores is None else \
        scores.reset_index().melt(id_vars="feature", value_name="score")["score"].to_numpy()
    return fig, long


def write_all(table: pd.DataFrame, stem: str | PathLike, *, title: str, label: str,
              scores: pd.DataFrame | None = None, note: str = "") -> list[Path]:
    """Write ``<stem>.csv``, ``<stem>.md`` and ``<stem>.tex`` atomically."""
    stem = Path(stem)
    paths = [stem.with_name(stem.name + ext) for ext in (".csv", ".md", ".tex")]
    caption = f"{title}. {note}" if note else title
    write_text(paths[0], to_csv(table))
    write_text(paths[1], to_markdown(table, title=title, scores=scores, note=note))
    write_text(paths[2], to_latex(table, caption=caption, label=label, scores=scores))
    return paths
