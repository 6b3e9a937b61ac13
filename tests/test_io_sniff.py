"""sniff_format(): the format comes from the content, not the file name."""

from __future__ import annotations

import bz2
import gzip
import shutil
from pathlib import Path

import pytest

from bcead.errors import InputError
from bcead.files.compressed import compression_of
from bcead.io.sniff import resolve_format, sniff_format

DATA = Path(__file__).parent / "data" / "io"
CASES = [(DATA / "rinex" / "gps_v2.obs", "rinex"), (DATA / "rinex" / "mixed_v3.rnx", "rinex"),
         (DATA / "gtsam" / "drive_base.gtsam", "gtsam"),
         (DATA / "gtsam" / "drive_S1_SSI1.gtsam", "gtsam"),
         (DATA / "smartloc" / "berlin_like_Input.txt", "smartloc"),
         (DATA / "smartloc" / "berlin_like_GT.txt", "smartloc")]


@pytest.mark.parametrize(("path", "fmt"), CASES, ids=[c[0].name for c in CASES])
def test_content_decides_even_under_a_misleading_name(tmp_path, path, fmt):
    disguised = tmp_path / "observations.gtsam.txt.19O"
    shutil.copyfile(path, disguised)
    assert sniff_format(disguised) == fmt
    assert resolve_format(disguised, "auto") == fmt


def test_compressed_files_are_sniffed(tmp_path):
    source = (DATA / "rinex" / "gps_v2.obs").read_bytes()
    (tmp_path / "a").write_bytes(gzip.compress(source))
    (tmp_path / "b").write_bytes(bz2.compress((DATA / "gtsam" / "drive_base.gtsam").read_bytes()))
    assert compression_of(tmp_path / "a") == "gzip" and sniff_format(tmp_path / "a") == "rinex"
    assert compression_of(tmp_path / "b") == "bz2" and sniff_format(tmp_path / "b") == "gtsam"
    import hatanaka

    (tmp_path / "c").write_bytes(hatanaka.rnx2crx(source.rstrip() + b"\n"))
    assert sniff_format(tmp_path / "c") == "rinex"


def test_unknown_content_and_explicit_formats(tmp_path):
    path = tmp_path / "x.txt"
    path.write_text("hello world\n")
    with pytest.raises(InputError, match="cannot tell the format") as info:
        sniff_format(path)
    assert info.value.line == 1
    assert resolve_format(path, "gtsam") == "gtsam"
    with pytest.raises(InputError, match="format 'csv' is not one of"):
        resolve_format(path, "csv")
    (tmp_path / "e").write_text("\n \n")
    with pytest.raises(InputError, match="file is empty"):
        sniff_format(tmp_path / "e")
