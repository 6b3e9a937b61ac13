"""The project's Parquet files: one writer, and reading with the columns a consumer needs."""

from __future__ import annotations

from collections.abc import Mapping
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


def write_parquet(frame: pd.DataFrame, path: str | PathLike, *,
                  metadata: Mapping[str, str | bytes] | None = None,
                  pandas_metadata: bool = True) -> None:
    """Write ``frame`` to Parquet atomically (zstd, no index): the project's one Parquet writer.

    ``metadata``: extra schema metadata (key -> text or bytes, e.g. a JSON document);
    ``pandas_metadata=False`` drops pandas' own (column types are then Arrow's), so that the
    bytes depend on the data alone.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    from bcead.files.atomic import atomic_path

    table = pa.Table.from_pandas(frame, preserve_index=False)
    meta = dict(table.schema.metadata or {}) if pandas_metadata else {}
    meta.update({k.encode(): v if isinstance(v, bytes) else v.encode()
                 for k, v in (metadata or {}).items()})
    with atomic_path(path) as tmp:
        pq.write_table(table.replace_schema_metadata(meta), tmp, compression="zstd")
