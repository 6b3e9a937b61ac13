"""ReplayOptions.ionosphere: the diagnostic replays without (residual) ionosphere."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from bcead.constants import GPS_L1_WAVELENGTH
from bcead.io.rinex_obs import read_obs
from bcead.replay.drive import replay_demo
from bcead.replay.scenario import ReplayOptions


def _demo(folder, ionosphere: str) -> tuple[pd.DataFrame, pd.DataFrame]:
    folder.mkdir()
    paths = {k: folder / k for k in ("out.19O", "nav.18n", "ref.xyz", "labels.parquet")}
    replay_demo(out=paths["out.19O"], nav_out=paths["nav.18n"], reference_out=paths["ref.xyz"],
                labels=paths["labels.parquet"], seed=3,
                options=ReplayOptions(ionosphere=ionosphere))
    return read_obs(paths["out.19O"]), pd.read_parquet(paths["labels.parquet"])


@pytest.fixture(scope="module")
def replays(tmp_path_factory):
    root = tmp_path_factory.mktemp("iono")
    return {name: _demo(root / name, name) for name in ("residual", "klobuchar", "none")}


def test_only_the_ionosphere_changes(replays):
    (raw, labels), (_, labels_k), (raw_0, labels_0) = (
        replays[k] for k in ("residual", "klobuchar", "none"))
    assert (labels_0["iono"] == 0.0).all()
    np.testing.assert_array_equal(labels_k["iono"], labels_k["iono_klobuchar"])
    assert (labels_k["iono_residual"] == 0.0).all() and labels["iono_residual"].abs().max() > 0.1
    for column in ("code_error", "phase_error", "tracked", "snr", "slip", "tropo"):
        assert labels[column].equals(labels_0[column]), column
    iono = labels.loc[labels["tracked"], "iono"].to_numpy()
    # code + I, phase - I (RINEX keeps 1 mm; the phase modulo whole cycles of the ambiguity)
    assert np.allclose(raw["pseudorange"] - raw_0["pseudorange"], iono, atol=2e-3)
    cycles = (raw["phase"] - raw_0["phase"] + iono) / GPS_L1_WAVELENGTH
    assert np.allclose(cycles, np.round(cycles), atol=0.02)


def test_unknown_ionosphere_is_rejected(tmp_path):
    with pytest.raises(ValueError, match=r"ionosphere.? must be one of"):
        _demo(tmp_path / "bad", "tec")
