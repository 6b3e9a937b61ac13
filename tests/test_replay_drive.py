"""Replay of a slice of a real drive over the real ephemerides (SP3 truth, broadcast receiver)."""

from __future__ import annotations

import numpy as np
import pytest

from bcead.io.dcb import read_dcb
from bcead.io.nav import read_nav
from bcead.io.rinex_obs import read_obs, write_rinex2_obs
from bcead.io.sp3 import read_sp3
from bcead.model.ephemeris import PreciseEphemeris
from bcead.replay import ReplayOptions, Trajectory, simulate
from bcead.replay.writers import rinex_header, write_labels


@pytest.fixture(scope="module")
def inputs(wvu):
    shared = wvu / "shared_data"
    truth = np.loadtxt(wvu / "truth" / "drive_2.xyz")[3000:3600]  # 60 s while driving
    dcb = {t.kind: dict(t) for t in (read_dcb(shared / "p1c1_12.DCB"),
                                      read_dcb(shared / "p1p2_12.DCB"))}
    return (Trajectory(2032, truth[:, 0], truth[:, 1:]), read_nav(shared / "brdc.18n"),
            PreciseEphemeris(read_sp3(shared / "rapid.sp3")), dcb)


def _replay(inputs, seed=5, variant="lq"):
    traj, nav, precise, dcb = inputs
    return simulate(traj, nav, precise=precise, dcb=dcb, seed=seed,
                    options=ReplayOptions(variant=variant))


def test_drive_slice_is_byte_identical_for_the_same_seed(inputs, tmp_path):
    files = []
    for k in range(2):
        replay = _replay(inputs)
        obs, lab = tmp_path / f"r{k}.19O", tmp_path / f"l{k}.parquet"
        write_rinex2_obs(replay.observations, obs, header=rinex_header(replay, marker="D2"))
        write_labels(replay, lab)
        files.append((obs.read_bytes(), lab.read_bytes()))
    assert files[0] == files[1]


def test_drive_slice_sees_a_realistic_sky(inputs, tmp_path):
    replay = _replay(inputs)
    obs = tmp_path / "d.19O"
    write_rinex2_obs(replay.observations, obs, header=rinex_header(replay, marker="D2"))
    raw = read_obs(obs)
    assert raw.attrs["interval"] == pytest.approx(np.median(np.diff(np.unique(raw["tow"]))))
    per_epoch = raw.groupby("tow").size()
    assert 5 <= per_epoch.median() <= 12
    assert raw["snr"].between(20, 56).all()
    labels = replay.labels
    assert set(labels["state"]) <= {"los", "shadowed", "nlos", "blocked"}
    # the SP3 clock reference (JPL) was put on GPS time: about -214 ns
    assert replay.meta["clock_reference_offset_s"] == pytest.approx(-2.14e-7, abs=5e-9)
    nlos = labels[labels["state"] == "nlos"]
    if len(nlos):
        assert (nlos["code_error"] - nlos["code_thermal"] - nlos["code_nlos"]).abs().max() < 1e-6


def test_lq_is_noisier_than_hq_on_the_same_environment(inputs):
    lq, hq = _replay(inputs, variant="lq"), _replay(inputs, variant="hq")
    assert (lq.labels["state"].to_numpy() == hq.labels["state"].to_numpy()).all()
    lq_err = lq.labels.loc[lq.labels["tracked"], "code_error"].abs().median()
    hq_err = hq.labels.loc[hq.labels["tracked"], "code_error"].abs().median()
    assert lq_err > 2 * hq_err


@pytest.fixture(scope="module")
def outage_slice(inputs, wvu):
    truth = np.loadtxt(wvu / "truth" / "drive_2.xyz")[7000:7900]  # an RTK outage: NLOS-rich
    _, nav, precise, dcb = inputs
    return Trajectory(2032, truth[:, 0], truth[:, 1:]), nav, precise, dcb


def test_carrier_phase_keeps_lock_modulo_a_cycle_through_nlos(outage_slice):
    """Regression: the carrier used to carry the full NLOS excess path (tens of metres, no
    slip, invisible to the code-minus-phase test); a PLL only sees it modulo a wavelength."""
    from bcead.constants import GPS_L1_WAVELENGTH

    for variant in ("hq", "lq"):
        lab = _replay(outage_slice, variant=variant).labels.sort_values(["sat", "epoch"])
        lab = lab.reset_index(drop=True)
        prev_tracked = lab["tracked"].shift(fill_value=False)
        same = (lab["sat"] == lab["sat"].shift()) & lab["tracked"] & prev_tracked
        nlos = lab["state"] == "nlos"
        change = same & ~lab["lock_start"] & ~lab["slip"] & (nlos != nlos.shift(fill_value=False))
        assert change.sum() >= 5
        assert lab["code_error"].diff()[change].abs().median() > 5.0  # the code jumps...
        step = lab["phase_error"].diff()[change].abs()
        assert step.max() < GPS_L1_WAVELENGTH / 2 + 0.05           # ...the carrier does not


def test_cli_fill_gaps_records_epochs_through_reference_gaps(wvu, tmp_path):
    from bcead.cli import main

    truth = np.loadtxt(wvu / "truth" / "drive_2.xyz")[3000:3150]
    gapped = np.delete(truth, np.s_[60:70], axis=0)             # a 1.1-s hole in the reference
    reference = tmp_path / "gapped.xyz"
    np.savetxt(reference, gapped, fmt="%.5f %.4f %.4f %.4f")
    nav = wvu / "shared_data" / "brdc.18n"
    epochs = {}
    for fill in ("0", "2"):
        out = tmp_path / f"fill{fill}.19O"
        argv = ["simulate", "--reference", str(reference), "--nav", str(nav), "--variant", "hq",
                "--seed", "3", "--fill-gaps", fill, "--out", str(out)]
        assert main(argv) == 0
        epochs[fill] = read_obs(out)["tow"].nunique()
    assert epochs["0"] == len(gapped)
    steps = np.round(np.diff(gapped[:, 0]) / 0.1)
    assert steps.max() * 0.1 <= 2.0                       # every gap of this slice is fillable
    assert epochs["2"] == int(steps.sum()) + 1 > len(gapped) + 10   # the whole 10-Hz grid


def test_cli_fill_gaps_rejects_negative_and_demo(tmp_path, capsys):
    from bcead.cli import main

    out = str(tmp_path / "o.19O")
    with pytest.raises(SystemExit) as exit_:  # an argument error, as an invalid choice
        main(["simulate", "--reference", "r.xyz", "--nav", "n.18n", "--fill-gaps", "-1",
              "--out", out])
    assert exit_.value.code == 2
    assert "--fill-gaps: must be >= 0, got -1" in capsys.readouterr().err
    assert main(["simulate", "--demo", "--fill-gaps", "2", "--out", out, "--nav-out", "n",
                 "--reference-out", "r"]) == 2
    assert "--fill-gaps is for drive replays" in capsys.readouterr().err
    assert not (tmp_path / "o.19O").exists()


def test_the_header_interval_is_the_written_epochs_spacing():
    """A 30-s replay says INTERVAL 30.000, not the simulator's internal 10 Hz."""
    import pandas as pd

    from bcead.replay.writers import output_interval

    obs = pd.DataFrame({"week": 2032, "tow": np.repeat(np.arange(0.0, 300.0, 30.0), 5)})
    assert output_interval(obs) == 30.0
    assert output_interval(obs.iloc[:5]) is None
