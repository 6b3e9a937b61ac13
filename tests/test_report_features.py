"""Feature tables: the paper's rows, three cell states, scores and the iteration note, colour in
LaTeX, figure data."""

from __future__ import annotations

import pytest

from bcead.errors import InputError
from bcead.report import features

SELECTIONS = [["rho", "phi"], ["Phi", "El.", "SS."], ["range", "phase", "cn0", "elevation"]]
STATES = [{"rho": "forced", "phi": "mcfs", "elevation": "mcfs", "azimuth": "unused"},
          {"rho": "mcfs", "phi": "forced", "elevation": "unused", "azimuth": "mcfs"}]
HISTORY = [{"iteration": 0, "selected": None},
           {"iteration": 1, "selected": ["rho", "phi", "elevation"], "feature_states": STATES[0],
            "features": ["rho", "phi", "elevation", "azimuth"], "scores": [0.0, 0.8, 0.4, 0.01]},
           {"iteration": 2, "selected": ["rho", "phi", "azimuth"], "feature_states": STATES[1],
            "features": ["rho", "phi", "elevation", "azimuth"], "scores": [0.5, 0.02, 0.0, 0.6]}]
SETTINGS = {"bce": {"stopping": "authors", "cost": "error", "max_iterations": 100},
            "bce_ad": {"stopping": "consecutive", "cost": "nll"}}


def test_table_rows_columns_and_aliases():
    table = features.feature_table(SELECTIONS)
    assert list(table.index) == ["rho", "Phi", "El.", "Az.", "SS."]
    assert list(table.columns) == ["it0", "it1", "it2"]
    assert table.loc["rho"].tolist() == ["mcfs", "unused", "mcfs"]
    assert table.loc["SS."].tolist() == ["unused", "mcfs", "mcfs"]
    assert (table.loc["Az."] == "unused").all()


def test_three_states_in_every_output():
    rep = features.report_from_diagnostics({"history": HISTORY, "settings": SETTINGS})
    assert rep.states.loc["rho"].tolist() == ["forced", "mcfs"]
    assert rep.states.loc["SS."].tolist() == ["unused", "unused"]  # absent feature
    assert rep.scores.loc["Phi"].tolist() == [0.8, 0.02]
    assert rep.scores.loc["SS."].isna().all()
    assert rep.note == ("BCE-AD ran 2 robust iterations after L2 (stopping rule 'consecutive' on "
                        "the 'nll' cost, at most 100).")
    assert features.to_csv(rep.states).splitlines()[1] == "rho,forced,mcfs"
    md = features.to_markdown(rep.states, title="Replay: f", scores=rep.scores, note=rep.note)
    assert "| rho | (Y) | Y |" in md and "| El. | Y | - |" in md
    assert "| Phi | 0.80 | 0.02 |" in md and rep.note in md
    tex = features.to_latex(rep.states, caption="f_1", label="tab:f", scores=rep.scores)
    assert r"$\rho$ & \cellcolor{green!8}(Y) & \cellcolor{green!25}Y \\" in tex
    assert r"$\Phi$ & 0.80 & 0.02 \\" in tex and r"\caption{f\_1}" in tex
    fig, data = features.feature_figure(rep.states, title="t", scores=rep.scores)
    assert data.columns.tolist() == ["feature", "iteration", "state", "code", "score"]
    rho = data[data["feature"] == "rho"]
    assert rho["state"].tolist() == ["forced", "mcfs"] and rho["code"].tolist() == [1, 2]
    assert rho["score"].tolist() == [0.0, 0.5]
    assert fig.axes[0].get_title() == "t"


def test_selections_without_states_are_read_as_mcfs():
    history = [{"iteration": 0, "selected": None},
               {"iteration": 1, "selected": ["rho", "phi"]},
               {"iteration": 2, "selected": ["phi", "snr"]}]
    table = features.table_from_diagnostics({"estimator": "bce-ad", "history": history})
    assert list(table.columns) == ["it0", "it1"]
    assert table.loc["SS."].tolist() == ["unused", "mcfs"]
    assert features.report_from_diagnostics(history).note == \
        "BCE-AD ran 2 robust iterations after L2."
    with pytest.raises(InputError, match="bce-ad"):
        features.table_from_diagnostics({"history": [{"iteration": 0}, {"iteration": 1}]})


def test_unknown_feature_or_state_is_rejected():
    with pytest.raises(InputError, match="unknown feature"):
        features.feature_table([["rho", "doppler"]])
    with pytest.raises(InputError, match="unknown state"):
        features.feature_table([{"rho": "maybe"}])


def test_control_columns_are_rows_with_their_scores():
    history = [dict(h) for h in HISTORY]
    history[1]["control_scores"] = {"noise": 0.0, "satellite": 0.43}
    history[2]["control_scores"] = {"noise": 0.01, "satellite": 0.39}
    settings = {**SETTINGS, "bce_ad": {**SETTINGS["bce_ad"], "mcfs": {"graph": "residuals"}}}
    rep = features.report_from_diagnostics({"history": history, "settings": settings})
    assert list(rep.states.index)[-2:] == ["Noise (ctrl)", "Sat. const. (ctrl)"]
    assert (rep.states.loc["Sat. const. (ctrl)"] == "control").all()
    assert rep.scores.loc["Sat. const. (ctrl)"].tolist() == [0.43, 0.39]
    assert "satellite" in rep.note and "graph from the residuals alone" in rep.note
    md = features.to_markdown(rep.states, title="t", scores=rep.scores, note=rep.note)
    assert "| Sat. const. (ctrl) | ctrl | ctrl |" in md
    assert "| Sat. const. (ctrl) | 0.43 | 0.39 |" in md
    assert "Sat. const. (ctrl) & \\textit{ctrl}" in features.to_latex(
        rep.states, caption="c", label="l", scores=rep.scores)
    _, data = features.feature_figure(rep.states, title="t", scores=rep.scores)
    sat = data[data["feature"] == "Sat. const. (ctrl)"]
    assert sat["code"].tolist() == [0, 0] and sat["score"].tolist() == [0.43, 0.39]
    assert features.to_csv(rep.states).splitlines()[-1] == "Sat. const. (ctrl),control,control"
