"""The optional per-satellite persistent code error of the replayed receiver."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from demo_files import demo_table, run_demo

from bcead.cli import main
from bcead.io.rinex_obs import read_obs


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    root = tmp_path_factory.mktemp("persistent")
    return (run_demo(root / "none"),
            run_demo(root / "biased", extra=("--persistent-code-bias", "4",
                                             "--persistent-code-bias-corr", "600")))


def test_default_has_no_persistent_error(pair):
    labels = pd.read_parquet(pair[0]["labels"])
    assert (labels["code_persistent"] == 0.0).all()


def test_persistent_error_is_added_to_the_code_only(pair):
    none, biased = (pd.read_parquet(p["labels"]) for p in pair)
    persistent = biased["code_persistent"].to_numpy(float)
    for column in ("code_thermal", "code_multipath", "code_nlos", "phase_error", "tracked",
                   "snr", "slip"):
        assert none[column].equals(biased[column]), column
    assert np.allclose(biased["code_error"] - none["code_error"], persistent, atol=1e-3)
    raw_none, raw_biased = read_obs(pair[0]["out"]), read_obs(pair[1]["out"])
    tracked = biased["tracked"].to_numpy(bool)
    assert np.allclose(raw_biased["pseudorange"] - raw_none["pseudorange"],
                       persistent[tracked], atol=2e-3)  # RINEX keeps 1 mm
    assert np.allclose(raw_biased["phase"], raw_none["phase"], atol=2e-3)


def test_persistent_error_is_per_satellite_and_slow(pair):
    labels = pd.read_parquet(pair[1]["labels"])
    per_sat = labels.groupby("sat")["code_persistent"]
    assert 2.0 < per_sat.mean().std() < 8.0  # sigma 4 m across satellites
    # over the 240-s demo a 600-s Gauss-Markov process moves little within a satellite
    assert per_sat.std().median() < 0.5 * labels["code_persistent"].std()
    step = per_sat.diff().abs()
    assert step.quantile(0.99) < 0.3  # smooth at 10 Hz: sigma sqrt(2 dt / tau) ~ 0.07 m


def test_negative_persistent_error_is_rejected(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:  # an argument error, as an invalid choice
        main(["simulate", "--demo", "--out", str(tmp_path / "o.19O"), "--nav-out",
              str(tmp_path / "n.18n"), "--reference-out", str(tmp_path / "r.xyz"),
              "--persistent-code-bias", "-1"])
    assert exit_.value.code == 2
    assert "--persistent-code-bias: must be >= 0, got -1" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_code_error_table_measures_the_persistent_error(pair):
    """The reference-residual table tells a persistent error from white noise of the same size."""
    from bcead.evaluate.code_errors import code_error_table, reference_code_errors
    from bcead.io.truth import read_reference

    stats = []
    for files in pair:
        table = demo_table(files)
        stats.append(code_error_table(reference_code_errors(table, read_reference(files["ref"]))))
    none, biased = (s["ALL"] for s in stats)
    assert none["persistent_std"] < 2.0 < 3.0 < biased["persistent_std"]
    assert none["satellite_bias_std"] < 2.0 < 3.0 < biased["satellite_bias_std"]
    assert abs(biased["fast_std"] - none["fast_std"]) < 0.5  # the fast part is the same
