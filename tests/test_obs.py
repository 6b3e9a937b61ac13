"""The observation table contract: conform, validate, Parquet round trip, sign conventions."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from bcead import obs
from bcead.errors import InputError


def _frame(n_epochs: int = 3) -> pd.DataFrame:
    rows = []
    for e in range(n_epochs):
        for prn in (3, 7):
            rows.append({"epoch": e, "week": 2032, "tow": 1000.0 + 0.1 * e, "system": "G",
                         "prn": prn, "sat": f"G{prn:02d}", "pseudorange": 2.1e7 + prn,
                         "sat_x": 1.5e7, "sat_y": 1.0e7, "sat_z": 1.8e7, "sat_clock": 10.0,
                         "relativity": 1.0, "code_bias": 0.5, "iono": 3.0, "tropo": 2.5,
                         "elevation": 40.0, "azimuth": 100.0, "rx_x": 0.0, "rx_y": 0.0,
                         "rx_z": 6.4e6})
    return pd.DataFrame(rows)


def test_conform_fills_optional_columns_and_orders():
    table = obs.conform(_frame())
    assert list(table.columns) == list(obs.COLUMN_NAMES)
    assert table["phase"].isna().all() and (table["arc"] == -1).all()
    assert (table["lli"] == 0).all()
    obs.validate(table)


def test_conform_names_missing_required_column():
    with pytest.raises(InputError, match="pseudorange"):
        obs.conform(_frame().drop(columns="pseudorange"), "x.parquet")


def test_parquet_round_trip_keeps_values_and_attrs(tmp_path):
    table = obs.conform(_frame())
    table.attrs = {"format": "test", "nominal": [1.0, 2.0, 3.0]}
    path = tmp_path / "t.parquet"
    obs.write_table(table, path)
    back = obs.read_table(path)
    pd.testing.assert_frame_equal(back, table)
    assert back.attrs == table.attrs


def test_validate_rejects_time_going_backwards():
    table = obs.conform(_frame())
    table.loc[table["epoch"] == 2, "tow"] = 999.0
    with pytest.raises(InputError, match="increase"):
        obs.validate(table, "t.parquet")


def test_validate_rejects_duplicate_satellite():
    frame = _frame()
    frame.loc[1, "prn"] = 3
    frame.loc[1, "sat"] = "G03"
    with pytest.raises(InputError, match="twice"):
        obs.validate(obs.conform(frame))


def test_corrections_follow_documented_signs():
    table = obs.conform(_frame(1))
    # -sat_clock + relativity + code_bias + iono + tropo = -10 + 1 + 0.5 + 3 + 2.5
    np.testing.assert_allclose(obs.code_correction(table), -3.0)
    # -sat_clock + relativity - iono + tropo = -10 + 1 - 3 + 2.5
    np.testing.assert_allclose(obs.phase_correction(table), -9.5)


def test_read_table_rejects_non_parquet(tmp_path):
    bad = tmp_path / "bad.parquet"
    bad.write_text("not parquet")
    with pytest.raises(InputError, match=r"bad\.parquet"):
        obs.read_table(bad)


def test_atomic_write_gives_normal_permissions_and_no_leftovers(tmp_path):
    import os
    import stat

    from bcead.files.atomic import atomic_path, write_text

    target = tmp_path / "out.txt"
    write_text(target, "x\n")
    mode = stat.S_IMODE(target.stat().st_mode)
    mask = os.umask(0)
    os.umask(mask)
    assert mode == 0o666 & ~mask
    with pytest.raises(RuntimeError), atomic_path(tmp_path / "never.txt") as tmp:
        tmp.write_text("partial")
        raise RuntimeError("boom")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.txt"]


def test_cli_lists_every_command_and_fails_on_bad_input_with_one_line(tmp_path, capsys):
    from bcead.cli import _command_modules, main

    with pytest.raises(SystemExit):
        main(["--help"])
    listing = capsys.readouterr().out
    assert all(name.replace("_", "-") in listing for name in _command_modules())
    bad = tmp_path / "bad.parquet"
    bad.write_text("nope")
    assert main(["estimate", str(bad), "--estimator", "l2", "--out", str(tmp_path / "t.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("bcead: error: ") and "bad.parquet" in err[0]
    assert not (tmp_path / "t.csv").exists()
