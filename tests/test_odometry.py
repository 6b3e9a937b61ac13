"""The odometry a table carries: reading odom3, the table path (observations -> Parquet ->
estimate), the integration between GNSS epochs, and bad input named by file and line."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from bcead import odometry as odo
from bcead.cli import main
from bcead.data.embedded import embedded_path
from bcead.datasets import Dataset
from bcead.errors import InputError
from bcead.ingest import TableSource, load_table
from bcead.io.smartloc import read_smartloc, read_smartloc_input, read_smartloc_odometry
from bcead.obs import read_table, write_table

DATA = Path(__file__).parent / "data" / "io" / "smartloc"
PART1 = "smartloc-part1/Berlin_Potsdamer_Platz_part1_Input.txt.gz"
PART1_RTK = "smartloc-part1/Berlin_Potsdamer_Platz_RTK_part1_Input.txt.gz"


@pytest.fixture(scope="module")
def part1() -> pd.DataFrame:
    """The embedded receiver-preprocessed part 1 as an observation table."""
    spec = Dataset.from_config("p1", {"kind": "smartloc", "files": {
        "obs": {"embedded": PART1}, "reference": {"embedded": PART1.replace("Input", "GT")}}})
    return load_table(spec)


@pytest.mark.parametrize("name", [PART1, PART1_RTK])
def test_part1_odometry_one_record_per_epoch_at_the_epoch_stamps(name: str) -> None:
    raw, odometry = read_smartloc_input(embedded_path(name))
    assert len(odometry) == 686 == raw["tow"].nunique() == raw.attrs["odometry_records"]
    records = odometry.records
    assert tuple(records.columns) == odo.COLUMNS and odometry.source == Path(name).name
    # the file's stamps: the odometry sits exactly on the epochs, 0.2 s apart (50 x 0.3 s)
    np.testing.assert_array_equal(records["tow"].to_numpy(), np.unique(raw["tow"]))
    spacing = np.round(np.diff(records["tow"].to_numpy()), 3)
    assert set(spacing) == {0.2, 0.3} and int(np.sum(spacing == 0.3)) == 50
    # constant variances; the lateral and vertical zeros are the constraints, not sensors
    assert records["var_vx"].eq(0.0025).all() and records["var_vy"].eq(0.0009).all()
    assert records["var_wz"].eq(4e-6).all()
    assert records[["vy", "vz", "wx", "wy"]].eq(0.0).all().all()
    assert records["vx"].min() >= 0.0 and records["vx"].max() < 9.0


def test_integration_on_the_embedded_file_is_the_trapezoid_rule(part1) -> None:
    odometry = odo.of(part1)
    t = np.unique(part1["tow"].to_numpy())
    inc = odo.integrate(odometry, t)
    v, dt = odometry.records["vx"].to_numpy(), np.diff(t)
    assert inc.covered.all() and inc.records == 686
    np.testing.assert_allclose(inc.delta[:, 0], 0.5 * (v[1:] + v[:-1]) * dt, rtol=1e-12)
    assert inc.delta[:, 0].sum() == pytest.approx(724.48, abs=0.01)
    # row-sum variances: var * dt^2 per interval when the records sit on the epochs, except the
    # first and last interval, whose outer record no other interval shares
    inner = inc.variance[1:-1]
    np.testing.assert_allclose(inner[:, 0], 0.0025 * (0.5 * (dt[1:-1] + dt[:-2]) * 0.5 * dt[1:-1]
                                                      + 0.5 * (dt[1:-1] + dt[2:]) * 0.5
                                                      * dt[1:-1]), rtol=1e-12)
    hold = odo.integrate(odometry, t, integration="hold")
    np.testing.assert_allclose(hold.delta[:, 0], v[1:] * dt, rtol=1e-12)
    np.testing.assert_allclose(hold.variance[:, 3], 4e-6 * dt**2, rtol=1e-12)


def test_records_between_epochs_are_interpolated_exactly() -> None:
    # speed 2 + 0.5 t sampled at 10 Hz with stamps of its own: its integral between the 5 Hz
    # epochs is exact under the trapezoid rule of the linear interpolant
    tr = np.arange(0.03, 10.0, 0.1)
    frame = pd.DataFrame({"week": 0, "tow": tr, "vx": 2.0 + 0.5 * tr, "vy": 0.0, "vz": 0.0,
                          "wx": 0.0, "wy": 0.0, "wz": 0.1, **{v: 1e-4 for v in odo.VARIANCES}})
    odometry = odo.Odometry.from_frame(frame, "made")
    t = np.arange(0.0, 10.01, 0.2)
    inc = odo.integrate(odometry, t)
    # intervals before the first record and after the last are not covered
    assert not inc.covered[0] and not inc.covered[-1] and inc.covered[1:-1].all()
    k = np.flatnonzero(inc.covered)
    exact = 2.0 * (t[k + 1] - t[k]) + 0.25 * (t[k + 1] ** 2 - t[k] ** 2)
    np.testing.assert_allclose(inc.delta[k, 0], exact, rtol=1e-12)
    np.testing.assert_allclose(inc.delta[k, 3], 0.1 * 0.2, rtol=1e-12)
    # the lumped variances keep the variance of the distance over all intervals exact:
    # sum_k var_k = sum_i (sum_k C_ki)^2 var_i, the variance of the total
    assert np.all(np.isinf(inc.variance[~inc.covered]))
    weights = np.zeros(len(tr))
    for i in range(len(tr)):   # the weight of record i in the total distance
        one = frame.assign(vx=(np.arange(len(tr)) == i).astype(float))
        weights[i] = odo.integrate(odo.Odometry.from_frame(one, "u"), t).delta[k, 0].sum()
    assert inc.variance[k, 0].sum() == pytest.approx(np.sum(weights**2) * 1e-4, rel=1e-12)


def test_a_gap_between_records_falls_back_to_the_random_walk() -> None:
    tr = np.r_[np.arange(0.0, 2.0, 0.2), np.arange(4.0, 6.01, 0.2)]
    frame = pd.DataFrame({"week": 0, "tow": tr, "vx": 5.0, "vy": 0.0, "vz": 0.0, "wx": 0.0,
                          "wy": 0.0, "wz": 0.0, **{v: 1e-4 for v in odo.VARIANCES}})
    t = np.arange(0.0, 6.01, 0.5)
    inc = odo.integrate(odo.Odometry.from_frame(frame, "gap"), t, max_gap_s=1.0)
    # intervals overlapping the 1.8 - 4.0 s gap: [1.5, 2], [2, 2.5], ..., [3.5, 4]
    np.testing.assert_array_equal(np.flatnonzero(~inc.covered), [3, 4, 5, 6, 7])
    np.testing.assert_allclose(inc.delta[inc.covered, 0], 2.5, rtol=1e-12)


def test_table_keeps_its_odometry_through_parquet(part1, tmp_path) -> None:
    odometry = odo.of(part1)
    assert odometry is not None and len(odometry) == 686
    assert odo.of(part1.iloc[:10]) is odometry        # copies share the records
    write_table(part1, tmp_path / "t.parquet")
    back = read_table(tmp_path / "t.parquet")
    assert back.equals(part1) and odo.of(back) == odometry
    assert "odometry" not in back.attrs.get("source", "")
    # the table setting 'odometry: false' leaves it out
    source = TableSource("smartloc", str(embedded_path(PART1)))
    import dataclasses

    plain = load_table(dataclasses.replace(source, settings=dataclasses.replace(
        source.settings, odometry=False)))
    assert odo.of(plain) is None and plain.equals(part1)
    write_table(plain, tmp_path / "plain.parquet")
    assert odo.of(read_table(tmp_path / "plain.parquet")) is None


def test_a_table_without_odometry_still_runs_and_odometry_asks_for_it(tmp_path) -> None:
    from demo_files import run_demo

    files = run_demo(tmp_path, seed=7)
    table = tmp_path / "table.parquet"
    assert main(["observations", "--obs", str(files["out"]), "--nav", str(files["nav"]),
                 "--out", str(table)]) == 0
    assert odo.of(read_table(table)) is None
    assert main(["estimate", str(table), "--estimator", "l2", "--out",
                 str(tmp_path / "l2.csv")]) == 0
    (tmp_path / "odo.yaml").write_text("motion: {model: odometry}\n")
    from bcead.estimators import make
    from bcead.settings import load_settings

    with pytest.raises(InputError, match="needs the recording's odometry, and this table has "
                                         "none"):
        make("l2", load_settings(tmp_path / "odo.yaml")).fit(read_table(table))


def _edit(tmp_path: Path, line: int, field: int, value: str) -> Path:
    lines = (DATA / "berlin_like_Input.txt").read_text().splitlines()
    tokens = lines[line - 1].split()
    assert tokens[0] == "odom3"
    tokens[field] = value
    lines[line - 1] = " ".join(tokens)
    path = tmp_path / "bad_Input.txt"
    path.write_text("\n".join(lines) + "\n")
    return path


ODOMETRY_LINES = [i + 1 for i, text in enumerate(
    (DATA / "berlin_like_Input.txt").read_text().splitlines()) if text.startswith("odom3")]

BAD = [(ODOMETRY_LINES[2], 1, "0.1", "time stamps must increase strictly, found 0.1"),
       (ODOMETRY_LINES[1], 8, "-0.0025", "variances must be >= 0"),
       (ODOMETRY_LINES[3], 2, "250", "speeds must be below 100 m/s"),
       (ODOMETRY_LINES[1], 7, "12", "turn rates must be below 10 rad/s"),
       (ODOMETRY_LINES[2], 2, "7.2x", "odom3 vx '7.2x' is not a finite number")]


@pytest.mark.parametrize(("line", "field", "value", "message"), BAD, ids=[b[3][:20] for b in BAD])
def test_bad_odometry_names_file_and_line(tmp_path, capsys, line, field, value, message):
    path = _edit(tmp_path, line, field, value)
    with pytest.raises(InputError, match=re.escape(message)) as info:
        read_smartloc_odometry(path)
    assert info.value.line == line and info.value.path == str(path)
    # the command line: one line naming the file and line, no table left behind
    out = tmp_path / "t.parquet"
    assert main(["observations", "--obs", str(path), "--format", "smartloc", "--out",
                 str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith(f"bcead: error: {path}:{line}: ") and not out.exists()


def test_pseudorange_reader_unchanged_and_zero_variance_named() -> None:
    raw = read_smartloc(DATA / "berlin_like_Input.txt")
    assert "odom3" not in raw.attrs["skipped_records"]
    odometry = read_smartloc_odometry(DATA / "berlin_like_Input.txt")
    zero = odo.Odometry.from_frame(odometry.records.assign(var_vy=0.0), "z.txt")
    with pytest.raises(InputError, match=r"z.txt: odometry record 1 \(tow 0\): var_vy must be "
                                         "> 0"):
        odo.integrate(zero, odometry.records["tow"].to_numpy())
