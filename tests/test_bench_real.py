"""bench.real_errors / bench.real_settings on generated libRSF files with known code errors."""

from __future__ import annotations

import numpy as np
from librsf_files import drive, pseudorange_lines, truth_lines, write

from bcead.io.smartloc import read_smartloc
from bcead.io.truth import read_reference
from bcead.model.build import complete_smartloc
from bench.real_errors import Recording, clean_clock_errors, epoch_features
from bench.real_settings import with_cn0_mask


def _recording(tmp_path, biased_sat: str | None = None, bias_m: float = 0.0) -> Recording:
    d = drive(epochs=30, systems="GREC", speed_m_s=0.0)
    lines = pseudorange_lines(d, other="imu")
    if biased_sat is not None:  # an NLOS-like delay on one satellite, from epoch 10 on
        system, prn = biased_sat[0], int(biased_sat[1:])
        bits = {"G": 1, "R": 4, "E": 8, "C": 32}[system]
        for k, line in enumerate(lines):
            tokens = line.split()
            if tokens[0] == "pseudorange3" and float(tokens[1]) >= 2.0 and \
                    (int(tokens[7]), int(tokens[8])) == (prn, bits):
                tokens[2] = f"{float(tokens[2]) + bias_m:.6f}"
                lines[k] = " ".join(tokens)
    obs = write(tmp_path / "x_Input.txt", lines)
    gt = write(tmp_path / "x_GT.txt", truth_lines(d))
    return Recording("x", complete_smartloc(read_smartloc(obs)), read_reference(gt, "smartloc"))


def test_exact_ranges_have_no_code_error_and_offsets_are_recovered(tmp_path):
    errors = clean_clock_errors(_recording(tmp_path), lambda rows: rows["elevation"] > 0)
    assert np.abs(errors["e"]).max() < 1e-3
    offsets = errors.attrs["offsets_m"]
    assert sorted(offsets) == ["C", "E", "R"]
    assert np.allclose([offsets[s] for s in "CER"], [55.0, -12.0, 31.0], atol=1e-3)
    features = epoch_features(errors)
    assert (features["n_sat"] == 11).all() and features["snapshot_error"].max() < 1e-3
    assert (features["hdop"] > 0).all() and (features["biased_share"] == 0).all()


def test_a_delayed_satellite_shows_as_positive_error_and_snapshot_error(tmp_path):
    errors = clean_clock_errors(_recording(tmp_path, "G17", 40.0),
                                lambda rows: rows["elevation"] > 30)  # G17 is at 20 deg
    delayed = (errors["sat"] == "G17") & (errors["tow"] >= 2.0)
    assert np.allclose(errors.loc[delayed, "e"], 40.0, atol=1e-3)
    assert np.abs(errors.loc[~delayed, "e"]).max() < 1e-3
    features = epoch_features(errors)
    late = features["tow"] >= 2.0
    assert (features.loc[late, "biased_share"] == 1 / 11).all()
    assert (features.loc[late, "snapshot_error"] > 1.0).all()
    assert features.loc[~late, "snapshot_error"].max() < 1e-3


def test_cn0_mask_keeps_rows_without_cn0_and_renumbers_epochs(tmp_path):
    table = _recording(tmp_path).table
    table.loc[table["sat"] == "G30", "snr"] = np.nan   # C/N0 30, not recorded here
    masked = with_cn0_mask(table, 41.0)
    assert set(masked["sat"]) == {"G05", "G12", "G24", "R03", "E11", "C21", "G30"}
    assert masked["epoch"].tolist() == sorted(masked["epoch"]) and masked["epoch"].max() == 29
    none = table.assign(snr=table["snr"].where(table["epoch"] != 3, 0.0))
    assert 3 not in set(with_cn0_mask(none, 41.0)["tow"].round(1) * 5)
