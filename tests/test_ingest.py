"""load_table: the one path from files to an observation table, for specs, sources and the CLI."""

from __future__ import annotations

from pathlib import Path

import pytest

from bcead.cli import main
from bcead.data.embedded import embedded_path
from bcead.datasets import Dataset
from bcead.errors import InputError
from bcead.ingest import TableSource, load_table
from bcead.io.gtsam_text import gtsam_to_table, read_gtsam_rows
from bcead.io.smartloc import read_smartloc
from bcead.model.build import complete_smartloc
from bcead.model.settings import ObservationSettings
from bcead.obs import read_table

DATA = Path(__file__).parent / "data" / "io"
PART1 = "smartloc-part1/Berlin_Potsdamer_Platz_part1_{}.txt.gz"


def test_an_embedded_smartloc_dataset_builds_the_readers_table():
    spec = Dataset.from_config("berlin_part1", {"kind": "smartloc", "files": {
        "obs": {"embedded": PART1.format("Input")},
        "reference": {"embedded": PART1.format("GT")}}})
    table = load_table(spec)
    direct = complete_smartloc(read_smartloc(embedded_path(PART1.format("Input"))))
    assert table.equals(direct) and table.attrs["elevation_mask_deg"] == 0.0


def test_a_gtsam_source_is_read_about_its_nominal_point():
    path = next(DATA.glob("gtsam/drive_*.gtsam"))
    point = (856514.1467, -4843013.0689, 4047939.8237)
    table = load_table(TableSource("auto", str(path),
                                   settings=ObservationSettings(nominal=point)))
    assert table.equals(gtsam_to_table(read_gtsam_rows(path), point, source=str(path)))
    assert table.attrs["nominal"] == list(point)


def test_the_command_with_a_spec_writes_the_same_table_as_with_flags(tmp_path):
    """bcead observations --spec (a demo written as a user's RINEX) == the same flags."""
    files = {"obs": tmp_path / "demo.19O", "nav": tmp_path / "demo.18n"}
    assert main(["simulate", "--demo", "--seed", "3", "--out", str(files["obs"]), "--nav-out",
                 str(files["nav"]), "--reference-out", str(tmp_path / "demo.xyz")]) == 0
    spec = Dataset.from_config("mine", {"kind": "wvu-rinex", "files": {
        "obs": str(files["obs"]), "nav": str(files["nav"]), "reference": "demo.xyz"},
        "table": {"elevation_mask_deg": 15.0, "tropo_mapping": "niell"}})
    spec.write(tmp_path / "mine.yaml")
    by_spec, by_flags = tmp_path / "spec.parquet", tmp_path / "flags.parquet"
    assert main(["observations", "--spec", str(tmp_path / "mine.yaml"), "--out",
                 str(by_spec)]) == 0
    assert main(["observations", "--obs", str(files["obs"]), "--nav", str(files["nav"]),
                 "--elevation-mask", "15", "--tropo", "niell", "--out", str(by_flags)]) == 0
    assert by_spec.read_bytes() == by_flags.read_bytes()
    table = read_table(by_spec)
    assert table["elevation"].min() >= 15.0 and table.attrs["tropo_model"] == "saastamoinen/niell"
    # a flag given with --spec overrides the spec
    assert main(["observations", "--spec", str(tmp_path / "mine.yaml"), "--elevation-mask",
                 "30", "--out", str(by_flags)]) == 0
    assert read_table(by_flags)["elevation"].min() >= 30.0


@pytest.mark.parametrize(("source", "message"), [
    (TableSource("rinex", "x.19o"), "needs --nav and/or --sp3"),
    (TableSource("nmea", "x.txt"), "format 'nmea' is not one of"),
])
def test_sources_that_cannot_make_a_table(source, message):
    with pytest.raises(InputError, match=message):
        load_table(source)
