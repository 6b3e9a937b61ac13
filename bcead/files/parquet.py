"""Reading the project's own Parquet outputs with the columns a consumer needs."""

from __future__ import annotations

from os import PathLike

import pandas as pd

from bcead.errors import InputError


def read_parquet(path: str | PathLike, columns: tuple[str, ...] | list[str],
                 what: str = "the file") -> pd.DataFrame:
    """The Parquet file ``path`` as a DataFrame; InputError if unreadable or lacking ``columns``.

    ``what`` names the file's content in the message, e.g. ``"replay labels"``.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        frame = pq.read_table(path).to_pandas()
    except (OSError, pa.ArrowInvalid) as exc:
        raise InputError(path, f"not a readable Parquet file ({exc})") from None
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise InputError(path, f"{what} lacks columns {missing}")
    return frame
