"""The embedded real recordings: present, verified against their manifest, readable."""

from __future__ import annotations

import gzip
import shutil

import pytest

from bcead.data import embedded
from bcead.errors import InputError
from bcead.io.smartloc import read_smartloc


def test_every_embedded_file_verifies_and_the_inputs_read():
    names = embedded.embedded_names()
    assert len(names) == 4
    for name in names:
        path = embedded.embedded_path(name)
        if name.endswith("_Input.txt.gz"):
            table = read_smartloc(path)
            assert set(table["system"]) == {"G", "R"}
            assert table["tow"].max() <= 142.1


def test_a_damaged_embedded_file_is_rejected(tmp_path, monkeypatch):
    name = embedded.embedded_names()[0]
    (tmp_path / name).parent.mkdir(parents=True)
    with gzip.open(embedded.EMBEDDED_ROOT / name, "rb") as src:
        content = src.read()
    with gzip.open(tmp_path / name, "wb") as dst:
        dst.write(content[:-10])
    shutil.copy(embedded.EMBEDDED_ROOT / "MANIFEST.tsv", tmp_path / "MANIFEST.tsv")
    monkeypatch.setattr(embedded, "EMBEDDED_ROOT", tmp_path)
    embedded._verified.cache_clear()
    with pytest.raises(InputError, match="damaged"):
        embedded.embedded_path(name)
    embedded._verified.cache_clear()


def test_an_unknown_name_lists_the_known_ones():
    with pytest.raises(InputError, match="expected one of"):
        embedded.embedded_path("nope.txt")
