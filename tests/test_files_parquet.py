"""The one reader of the project's own Parquet outputs: columns checked, errors name the file."""

from __future__ import annotations

import pandas as pd
import pytest

from bcead.errors import InputError
from bcead.files.parquet import read_parquet


def test_reads_a_frame_with_the_columns(tmp_path):
    path = tmp_path / "t.parquet"
    pd.DataFrame({"a": [1, 2], "b": [3.0, 4.0]}).to_parquet(path)
    assert read_parquet(path, ("a",)).shape == (2, 2)


@pytest.mark.parametrize(("content", "message"), [
    (b"not parquet at all", "not a readable Parquet file"),
    (None, "replay labels lacks columns ['c']"),
])
def test_rejects_unreadable_files_and_missing_columns(tmp_path, content, message):
    path = tmp_path / "t.parquet"
    if content is None:
        pd.DataFrame({"a": [1]}).to_parquet(path)
    else:
        path.write_bytes(content)
    with pytest.raises(InputError, match=message.replace("[", r"\[").replace("]", r"\]")) as err:
        read_parquet(path, ("a", "c"), "replay labels")
    assert str(path) in str(err.value)
