"""C/N0 from the RINEX signal-strength digit (issue 20.5): counted, said, and unused unless asked.

A file without an S observation has only the SSI digit (1-9) of each code and phase; the reader
maps it to ``6 SSI + 3`` dB-Hz and marks those rows. The table builder leaves their C/N0
unknown (NaN) unless ``table.cn0_from_ssi`` is set, so neither the C/N0 weighting nor BCE-AD's
snr feature uses a coarse digit by default; the table's attrs and the estimator diagnostics
count the rows. Files: a dual-frequency replay written without S1 (``--signal-strength ssi``,
the layout of many station files) and the RINEX 3 fixture whose GPS records have no S1C.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

import numpy as np
import pytest

from bcead.cli import main
from bcead.core.problem import Problem
from bcead.estimators.bce_ad import augmented_features
from bcead.ingest import TableSource, load_table
from bcead.io.rinex_obs import read_obs
from bcead.model.settings import ObservationSettings
from bcead.obs import read_table, write_table
from bcead.replay.drive import replay_demo
from bcead.replay.scenario import ReplayOptions
from bcead.settings import Settings

FIXTURE = Path(__file__).parent / "data" / "io" / "rinex" / "mixed_v3.rnx"


@pytest.fixture(scope="module")
def station(tmp_path_factory):
    folder = tmp_path_factory.mktemp("ssi")
    paths = {"out": folder / "ssi.19O", "nav": folder / "demo.18n", "ref": folder / "demo.xyz"}
    replay_demo(out=paths["out"], nav_out=paths["nav"], reference_out=paths["ref"], seed=8,
                variant="hq", options=ReplayOptions(signal_strength="ssi"))
    return paths


def _table(paths, **settings):
    return load_table(TableSource("rinex", str(paths["out"]), nav=str(paths["nav"]),
                                  settings=ObservationSettings(**settings)))


def test_the_reader_marks_the_rows_whose_cn0_is_a_digit():
    raw = read_obs(FIXTURE)
    gps = raw["system"] == "G"
    assert raw.loc[gps, "snr_from_ssi"].all() and not raw.loc[~gps, "snr_from_ssi"].all()
    assert raw.attrs["snr_from_ssi"] == int(raw["snr_from_ssi"].sum())
    assert set(raw.loc[gps, "snr"]) <= {6.0 * d + 3.0 for d in range(1, 10)}


def test_the_table_leaves_a_digit_unknown_and_counts_it(station, caplog):
    with caplog.at_level(logging.WARNING):
        table = _table(station)
    assert table["snr"].isna().all()
    assert table.attrs["cn0_from_ssi"] == {"rows": len(table), "of": len(table), "kept": False}
    said = [r.getMessage() for r in caplog.records if "signal-strength digit" in r.getMessage()]
    assert len(said) == 1 and "table.cn0_from_ssi: true keeps them" in said[0]
    kept = _table(station, cn0_from_ssi=True)
    assert kept.attrs["cn0_from_ssi"]["kept"] and kept["snr"].between(9.0, 57.0).all()
    np.testing.assert_array_equal((kept["snr"] - 3.0) % 6.0, 0.0)


def test_neither_the_weighting_nor_bce_ad_uses_it_by_default(station, caplog):
    cn0 = Settings.from_mapping({"noise": {"weighting": "cn0"}})
    unknown, kept = _table(station), _table(station, cn0_from_ssi=True)
    with caplog.at_level(logging.WARNING):
        problem = Problem(unknown, cn0)
    assert any("have no C/N0" in r.getMessage() for r in caplog.records)
    base = cn0.noise.code_var_m2
    np.testing.assert_allclose(problem.apriori.sigmas()[:, 0] ** 2, base)
    assert not np.allclose(Problem(kept, cn0).apriori.sigmas()[:, 0] ** 2, base)
    wanted = ("rho", "phi", "elevation", "snr")
    zeros = np.zeros((problem.layout.n_meas, 2))
    assert augmented_features(problem, zeros, wanted).names == ["rho", "phi", "elevation"]
    with_digit = Problem(kept, Settings())
    assert "snr" in augmented_features(with_digit, zeros, wanted).names


def test_the_estimator_diagnostics_count_it(station, tmp_path):
    table = tmp_path / "t.parquet"
    write_table(_table(station), table)
    assert read_table(table).attrs["cn0_from_ssi"]["rows"] > 0
    diagnostics = tmp_path / "d.json"
    assert main(["estimate", str(table), "--estimator", "l2", "--out", str(tmp_path / "t.csv"),
                 "--diagnostics", str(diagnostics)]) == 0
    counted = json.loads(diagnostics.read_text())["table_attrs"]["cn0_from_ssi"]
    assert counted["kept"] is False and counted["rows"] == counted["of"] > 0
