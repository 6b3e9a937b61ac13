"""The GPS ionosphere-free combination (issue 20.1): reading the second frequency of real files,
the combination's formula and biases, its noise, and the whole path on dual-frequency replays.

The replays are the embedded demo (and a drive over its reference) written by ``bcead simulate
--dual-frequency`` (:mod:`bcead.replay.second_frequency`): their truth says what the
combination must remove (the ionosphere, scaled by (f1/f2)^2 at L2) and keep (no satellite
bias with P1 / P2; the CODE P1-C1 bias of C/A code).
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from bcead.errors import InputError
from bcead.evaluate.code_errors import reference_code_errors
from bcead.ingest import TableSource, load_table
from bcead.io.dcb import read_dcb
from bcead.io.nav import read_nav
from bcead.io.rinex_obs import SECOND_FREQUENCY_COLUMNS, read_obs
from bcead.io.truth import read_reference
from bcead.model.build import build_table
from bcead.model.combination import A1, A2, NOISE_FACTOR, WAVELENGTH, combine
from bcead.model.ephemeris import BroadcastEphemeris
from bcead.model.settings import ObservationSettings
from bcead.replay.drive import replay_demo, replay_drive
from bcead.replay.scenario import ReplayOptions
from bcead.replay.second_frequency import GAMMA, LAMBDA_2

SAMPLES = Path(__file__).parent / "data" / "georinex"
IONO_FREE = ObservationSettings(iono="iono_free")
DUAL = ReplayOptions(dual_frequency=True)


# -- the formula and the reader, on real files ----------------------------------------------

def test_the_coefficients_are_is_gps_200s():
    f1, f2 = 1575.42e6, 1227.60e6
    gamma = (f1 / f2) ** 2
    assert pytest.approx(gamma / (gamma - 1)) == A1 and pytest.approx(1 / (gamma - 1)) == A2
    assert pytest.approx(1.0) == A1 - A2                 # geometry, clocks, tropo: kept
    assert A1 / f1**2 - A2 / f2**2 == pytest.approx(0.0, abs=1e-30)   # I / f^2: removed
    assert pytest.approx(2.978, abs=5e-4) == NOISE_FACTOR  # RTKLIB rounds it to 3
    assert pytest.approx(0.1070, abs=1e-4) == WAVELENGTH   # the narrow lane


@pytest.mark.parametrize(("name", "types"), [
    ("demo.10o", {"P1": "P1", "P2": "P2", "C2": None, "L2": "L2"}),
    ("demo3.10o", {"P1": "C1P", "P2": "C2P", "C2": None, "L2": "L2P"}),
])
def test_the_second_frequency_of_the_georinex_samples(name, types):
    raw = read_obs(SAMPLES / name, systems="G", second_frequency=True)
    assert raw.attrs["second_signals"] == types
    assert set(SECOND_FREQUENCY_COLUMNS) <= set(raw.columns)
    g07 = raw[raw["sat"] == "G07"].iloc[0]      # the file's first G07 record, as written
    assert (g07["pseudorange"], g07["pseudorange_p1"], g07["pseudorange_2"]) == (
        22227666.760, 22600658.277, 22600648.232)
    assert g07["phase_2"] == pytest.approx(91018570.225 * LAMBDA_2, abs=1e-6)
    l1_only = read_obs(SAMPLES / name, systems="G")
    pd.testing.assert_frame_equal(raw[list(l1_only.columns)], l1_only)   # L1 untouched
    combined, counts = combine(raw, name)
    both = raw["pseudorange_p1"].notna() & raw["pseudorange_2"].notna()
    expected = A1 * raw["pseudorange_p1"] - A2 * raw["pseudorange_2"]
    np.testing.assert_allclose(combined["pseudorange"][both], expected[both], rtol=0, atol=1e-6)
    assert counts["p1"] == int(both.sum()) and counts["c1"] == 0


def test_l2_wavelength_factor_2_leaves_the_l2_phase_out(caplog):
    """demo.10o declares half-cycle L2 (WAVELENGTH FACT L1/2 1 2) for G14, G18, G19."""
    raw = read_obs(SAMPLES / "demo.10o", systems="G", second_frequency=True)
    half = raw["sat"].isin(["G14", "G18", "G19"])
    assert raw.loc[half, "phase_2"].isna().all() and raw.loc[~half, "phase_2"].notna().any()


def test_a_file_with_one_frequency_is_a_one_line_error(tmp_path):
    from demo_files import run_demo

    files = run_demo(tmp_path, seed=2)        # the demo: C1 L1 D1 S1
    run = subprocess.run([sys.executable, "-m", "bcead.cli", "observations", "--obs",
                          str(files["out"]), "--nav", str(files["nav"]), "--iono", "iono_free",
                          "--out", str(tmp_path / "t.parquet")], capture_output=True, text=True)
    assert run.returncode == 2 and len(run.stderr.splitlines()) == 1, run.stderr
    assert run.stderr.startswith(f"bcead: error: {files['out'].name}: iono 'iono_free' needs "
                                 "two GPS frequencies")
    assert "observation types are C1 L1 D1 S1" in run.stderr
    assert not (tmp_path / "t.parquet").exists()


def test_iono_free_is_gps_only():
    raw = read_obs(SAMPLES / "demo.10o", second_frequency=True)
    nav = read_nav(SAMPLES / "demo.10n")
    with pytest.raises(InputError, match="GPS L1 and L2 only; set systems to G"):
        build_table(raw, BroadcastEphemeris(nav), settings=ObservationSettings(
            iono="iono_free", systems=("G", "R")))


# -- dual-frequency replays -------------------------------------------------------------------

def _demo(folder: Path, **options) -> dict[str, Path]:
    folder.mkdir(parents=True)
    paths = {"out": folder / "demo.19O", "nav": folder / "demo.18n", "ref": folder / "demo.xyz",
             "labels": folder / "labels.parquet"}
    replay_demo(out=paths["out"], nav_out=paths["nav"], reference_out=paths["ref"],
                labels=paths["labels"], variant="hq", seed=11,
                options=ReplayOptions(dual_frequency=True, **options))
    return paths


@pytest.fixture(scope="module")
def replays(tmp_path_factory):
    root = tmp_path_factory.mktemp("dual")
    return {"residual": _demo(root / "residual"), "none": _demo(root / "none", ionosphere="none")}


def test_the_combination_removes_the_replayed_ionosphere(replays):
    """Two replays that differ only by their ionosphere have the same combination."""
    raw = {k: read_obs(p["out"], second_frequency=True) for k, p in replays.items()}
    labels = pd.read_parquet(replays["residual"]["labels"])
    iono = labels.loc[labels["tracked"], "iono"].to_numpy()
    with_iono, without = raw["residual"], raw["none"]
    assert with_iono[["tow", "sat"]].equals(without[["tow", "sat"]]) and iono.mean() > 1.0
    # RINEX keeps 1 mm: the codes carry I and gamma I, the combination none of it
    np.testing.assert_allclose(with_iono["pseudorange"] - without["pseudorange"], iono,
                               atol=2e-3)
    np.testing.assert_allclose(with_iono["pseudorange_2"] - without["pseudorange_2"],
                               GAMMA * iono, atol=2e-3)
    combined = {k: combine(r, k)[0] for k, r in raw.items()}
    difference = combined["residual"]["pseudorange"] - combined["none"]["pseudorange"]
    assert np.abs(difference).max() < 5e-3
    # the phases: -I, -gamma I, and whole cycles of the ambiguities chosen at each lock
    cycles_2 = (with_iono["phase_2"] - without["phase_2"] + GAMMA * iono) / LAMBDA_2
    assert np.allclose(cycles_2, np.round(cycles_2), atol=0.02)
    phase = (combined["residual"]["phase"] - combined["none"]["phase"]).to_numpy()
    by_sat = pd.Series(phase).groupby(with_iono["sat"].to_numpy()).diff().abs()
    assert (by_sat.dropna() < 5e-3).mean() > 0.99    # constant within each lock


def test_the_iono_free_table_carries_no_satellite_bias(replays):
    """Broadcast clocks and P1 / P2: no TGD, no DCB; the demo's TGDs reach 1.8 m at L1."""
    paths = replays["residual"]
    source = TableSource("rinex", str(paths["out"]), nav=str(paths["nav"]), settings=IONO_FREE)
    table = load_table(source)
    assert (table["code_bias"] == 0).all() and (table["iono"] == 0).all()
    assert (table["wavelength"] == WAVELENGTH).all()
    assert table.attrs["iono_model"] == "iono_free"
    assert table.attrs["code_noise_factor"] == table.attrs["phase_noise_factor"] == NOISE_FACTOR
    assert table.attrs["combination"]["c1"] == 0 and table.attrs["combination"]["p1"] == len(
        table)
    errors = reference_code_errors(table, read_reference(paths["ref"]))
    per_satellite = errors.groupby("sat")["error"].median()
    l1 = load_table(TableSource("rinex", str(paths["out"]), nav=str(paths["nav"])))
    tgd_m = l1.groupby("sat")["code_bias"].first()    # c TGD: what an L1 user applies
    tgd_m = tgd_m.reindex(per_satellite.index).to_numpy()
    assert np.abs(tgd_m).max() > 1.0
    # an IF user applying c TGD (or gamma c TGD) would leave -1 (or -gamma) of it per satellite
    slope = np.polyfit(tgd_m, per_satellite.to_numpy(), 1)[0]
    assert abs(slope) < 0.2, (slope, per_satellite.to_dict(), tgd_m)


def _dcb_file(path: Path, kind: str, values: dict[str, float]) -> Path:
    rows = "".join(f"{sat}{'':23s}{ns:9.3f}{0.002:12.3f}\n" for sat, ns in values.items())
    path.write_text(f"CODE'S MONTHLY GPS {kind} DCB SOLUTION, YEAR-MONTH 18-12\n\n"
                    f"DIFFERENTIAL ({kind}) CODE BIASES FOR SATELLITES AND RECEIVERS:\n\n"
                    "PRN / STATION NAME        VALUE (NS)  RMS (NS)\n"
                    "***   ****************    *****.***   *****.***\n" + rows)
    return path


@pytest.fixture(scope="module")
def with_dcb(replays, tmp_path_factory):
    """A replay over the demo's reference with CODE P1-C1 and P1-P2 biases (+-2 / +-6 ns)."""
    folder = tmp_path_factory.mktemp("dcb")
    sats = [f"G{p:02d}" for p in range(1, 33)]
    rng = np.random.default_rng(4)
    p1c1 = _dcb_file(folder / "P1C1.DCB", "P1-C1",
                     dict(zip(sats, rng.uniform(-2, 2, 32), strict=True)))
    p1p2 = _dcb_file(folder / "P1P2.DCB", "P1-P2",
                     dict(zip(sats, rng.uniform(-6, 6, 32), strict=True)))
    demo = replays["residual"]
    replay_drive(reference=demo["ref"], nav_path=demo["nav"], out=folder / "dcb.19O",
                 dcb_paths=(p1c1, p1p2), variant="hq", seed=5, options=DUAL)
    return folder / "dcb.19O", demo, read_dcb(p1c1), read_dcb(p1p2)


def _corrected_by_satellite(table: pd.DataFrame) -> pd.Series:
    key = table["tow"].round(3).astype(str) + table["sat"]
    return pd.Series((table["pseudorange"] - table["code_bias"]).to_numpy(), index=key)


def test_c_a_code_needs_the_p1_c1_bias(with_dcb, caplog):
    """C1 + P2 with the P1-C1 DCB equals P1 + P2 (but for the thermal noise); without it, the
    combination keeps -a1 c DCB(P1-C1) per satellite."""
    obs, demo, p1c1, p1p2 = with_dcb
    nav = read_nav(demo["nav"])
    raw = read_obs(obs, second_frequency=True)
    c1_only = raw.assign(pseudorange_p1=np.nan)          # a C1 / P2 receiver
    build = {"p1": (raw, [p1c1, p1p2]), "c1_dcb": (c1_only, [p1c1, p1p2]),
             "c1_no_dcb": (c1_only, [p1p2])}
    tables = {k: build_table(r, BroadcastEphemeris(nav), nav=nav, dcb=d, settings=IONO_FREE)
              for k, (r, d) in build.items()}
    assert (tables["p1"]["code_bias"] == 0).all()        # P1 / P2 refer to the clocks
    assert tables["c1_dcb"].attrs["combination"]["c1"] == len(tables["c1_dcb"])
    assert "use C1 code without a P1-C1 DCB table" in caplog.text
    p1 = _corrected_by_satellite(tables["p1"])
    sats = tables["p1"]["sat"].to_numpy()
    offsets = {name: (_corrected_by_satellite(tables[name]).reindex(p1.index) - p1)
               .groupby(sats).median() for name in ("c1_dcb", "c1_no_dcb")}
    bias = -A1 * 0.299792458 * np.array([p1c1[s] for s in offsets["c1_dcb"].index])  # m
    assert np.abs(bias).max() > 1.0
    # per satellite (thermal noise of C1 vs P1 aside): without the DCB, -a1 c DCB(P1-C1) stays
    assert np.polyfit(bias, offsets["c1_no_dcb"].to_numpy(), 1)[0] == pytest.approx(1.0, abs=0.3)
    assert abs(np.polyfit(bias, offsets["c1_dcb"].to_numpy(), 1)[0]) < 0.3
    # and the two C1 tables differ by exactly that bias, row by row
    difference = (tables["c1_dcb"]["code_bias"] - tables["c1_no_dcb"]["code_bias"]).to_numpy()
    expected = -A1 * 0.299792458 * np.array([p1c1[s] for s in tables["c1_dcb"]["sat"]])
    np.testing.assert_allclose(difference, expected, atol=1e-9)


def test_the_combination_noise_reaches_every_noise_model(replays):
    from bcead.core.problem import Problem
    from bcead.settings import Settings

    paths = replays["residual"]
    table = load_table(TableSource("rinex", str(paths["out"]), nav=str(paths["nav"]),
                                   settings=IONO_FREE))
    plain = table.copy()
    plain.attrs = {k: v for k, v in table.attrs.items() if not k.endswith("noise_factor")}
    cov = [Problem(t, Settings()).apriori.sigmas() ** 2 for t in (table, plain)]
    np.testing.assert_allclose(cov[0] / cov[1], NOISE_FACTOR**2, rtol=1e-12)  # code and phase


def test_the_iono_free_spp_scales_the_receiver_noise():
    from bcead.model.spp import SppSettings, code_variance, scaled_noise

    s = SppSettings()
    el = np.array([15.0, 60.0])
    receiver = code_variance(el, s) - s.code_bias_sigma_m**2 - s.ephemeris_sigma_m**2
    scaled = code_variance(el, scaled_noise(s, NOISE_FACTOR)) - s.code_bias_sigma_m**2 \
        - s.ephemeris_sigma_m**2
    np.testing.assert_allclose(scaled / receiver, NOISE_FACTOR**2)
    assert math.isclose(NOISE_FACTOR**2, 8.87, rel_tol=1e-3)   # RTKLIB varerr: x 9
