"""The dataset registry: one source of truth with the upstream manifests, strict parsing."""

from __future__ import annotations

from pathlib import Path

import pytest

from bcead.data.registry import (
    LIBRSF,
    WVU,
    format_registry,
    load_registry,
    read_manifest,
    registry_from_manifests,
)
from bcead.errors import InputError

REPO = Path(__file__).resolve().parents[1]
REGISTRY = REPO / "config" / "datasets.tsv"
HEADER = "repository\tpath\turl\tgit_blob_sha1\tsize_bytes\tlicense\n"
SHA = "0353449061ce5acbae162dafc3785758b984509d"


def test_committed_registry_equals_the_one_generated_from_manifests(mirror):
    entries = registry_from_manifests(mirror / "wvu-gnssdata" / "MANIFEST.tsv",
                                      mirror / "librsf-formats" / "MANIFEST.tsv")
    assert REGISTRY.read_text(encoding="utf-8") == format_registry(entries)
    # the smartLoc manifest is a subset of libRSF's, with the same rows
    smartloc = read_manifest(mirror / "smartloc-MANIFEST.tsv", LIBRSF)
    assert set(smartloc) <= set(entries)


def test_registry_rows_are_pinned_and_complete():
    registry = load_registry(REGISTRY)
    assert len(registry.entries("wvu-gnssdata")) == 41
    assert len(registry.entries("librsf")) == 32
    truth = registry[("wvu-gnssdata", "truth/drive_1.xyz")]
    assert truth.url == ("https://raw.githubusercontent.com/wvu-navLab/GnssData/"
                         f"{WVU.commit}/truth/drive_1.xyz")
    assert truth.git_blob_sha1 == SHA and truth.size_bytes == 567683
    big = registry[("wvu-gnssdata", "rinex/drive_1_hq.19O")]
    assert big.size_bytes is None
    loc = registry[("librsf", "datasets/smartLoc/Berlin_Potsdamer_Platz_Input.txt")]
    assert loc.license == "CC-BY-SA-4.0" and LIBRSF.commit in loc.url
    chemnitz = registry[("librsf", "datasets/Chemnitz City/Chemnitz_Input.txt")]
    assert chemnitz.size_bytes is None and chemnitz.license == "CC-BY-SA-4.0"
    assert chemnitz.url.endswith(f"{LIBRSF.commit}/datasets/Chemnitz%20City/Chemnitz_Input.txt")
    urban = [e for e in registry.entries("librsf") if e.path.startswith("datasets/UrbanNav/")]
    assert len(urban) == 7 and {e.license for e in urban} == {"CC-BY-NC-SA-4.0"}
    zips = [e.path.rsplit("/", 1)[1] for e in urban if e.path.endswith(".zip")]
    assert zips == ["UrbanNav_HK_Deep_Urban.zip", "UrbanNav_HK_Harsh_Urban_.zip",
                    "UrbanNav_HK_Medium_Urban.zip", "UrbanNav_TK_Obaida.zip",
                    "UrbanNav_TK_Shinjuku.zip"]
    rtk = registry[("librsf", "datasets/smartLoc-RTKLIB/Berlin_Potsdamer_Platz_RTK_Input.txt")]
    assert rtk.size_bytes == 2928668 and rtk.license == "CC-BY-SA-4.0"
    # the two identical blobs under different paths are both registered
    same = [e for e in registry.values() if e.git_blob_sha1.startswith("524745f7")]
    assert {e.path for e in same} == {"gtsam/drive_1_hq.gtsam", "gtsam_ice/drive_1_hq.gtsam"}


def test_unknown_entry_names_the_registry(tmp_path):
    path = tmp_path / "r.tsv"
    path.write_text(HEADER + f"a\tb.txt\thttps://x/b.txt\t{SHA}\t3\tMIT\n")
    with pytest.raises(InputError, match=r"r\.tsv: no entry for repository 'a' path 'c'"):
        load_registry(path)[("a", "c")]


@pytest.mark.parametrize(("row", "expected"), [
    (f"a\tb\thttps://x\t{SHA}\t3", "expected 6 tab-separated fields"),
    (f"a\tb\thttps://x\t{SHA[:-1]}\t3\tMIT", "not 40 lower-case hex digits"),
    (f"a\tb\tftp://x\t{SHA}\t3\tMIT", "is not an http"),
    (f"a\tb\thttps://x\t{SHA}\tbig\tMIT", "neither a byte count"),
    (f"a\t../b\thttps://x\t{SHA}\t3\tMIT", "relative without"),
])
def test_malformed_rows_are_rejected_with_their_line(tmp_path, row, expected):
    path = tmp_path / "r.tsv"
    path.write_text(HEADER + f"a\tok\thttps://x\t{SHA}\tNA\tMIT\n" + row + "\n")
    with pytest.raises(InputError, match=expected) as info:
        load_registry(path)
    assert info.value.line == 3


def test_wrong_header_and_duplicates(tmp_path):
    path = tmp_path / "r.tsv"
    path.write_text("repo\tpath\n")
    with pytest.raises(InputError, match="header must be"):
        load_registry(path)
    row = f"a\tb\thttps://x\t{SHA}\t\tMIT\n"
    path.write_text(HEADER + row + row)
    with pytest.raises(InputError, match="duplicate entry a/b"):
        load_registry(path)
