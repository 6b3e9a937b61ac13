"""The one path from files to an observation table: :func:`load_table`.

``bcead observations``, the workflow (through it), the benchmarks and the tests build every table
here, from a dataset spec (:class:`bcead.datasets.Dataset`) or a :class:`TableSource` (the
observation file, its ephemerides and the :class:`~bcead.model.settings.ObservationSettings`).
Each observation format has one builder in :data:`BUILDERS`; adding a format is one function
and one entry there.

Examples
--------
>>> from bcead.datasets import Dataset
>>> spec = Dataset.from_config("demo_standard", {"kind": "demo"})
>>> source = TableSource.of(spec)
>>> source.format, source.nav
('rinex', 'resources/simulations/demo_standard/nav.rnx')
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from bcead.errors import InputError
from bcead.model.settings import ObservationSettings

if TYPE_CHECKING:
    import pandas as pd

    from bcead.datasets import Dataset

__all__ = ["BUILDERS", "TableSource", "load_table"]


@dataclass(frozen=True)
class TableSource:
    """What an observation table is built from.

    Attributes
    ----------
    format : str
        A key of :data:`BUILDERS`, or ``"auto"`` (sniffed from the content of ``obs``).
    obs : str
        The observation file (plain or compressed).
    nav, sp3 : str, optional
        RINEX broadcast navigation and SP3 precise ephemerides (RINEX observations).
    dcb : tuple of str
        CODE DCB files (P1-C1, P1-P2).
    settings : ObservationSettings
        How the table is built (its ``nominal`` is the point of ``.gtsam`` files and of
        ``apriori='nominal'``).
    """

    format: str
    obs: str
    nav: str | None = None
    sp3: str | None = None
    dcb: tuple[str, ...] = ()
    settings: ObservationSettings = field(default_factory=ObservationSettings)

    @classmethod
    def of(cls, spec: Dataset, data_dir: str | os.PathLike | None = "data") -> TableSource:
        """The table source of dataset ``spec`` (registry files under ``data_dir``; None: the
        verified copies in the user cache)."""
        files = spec.table_files(data_dir)
        return cls(spec.format, files["obs"], files.get("nav"), files.get("sp3"),
                   tuple(files.get("dcb", ())), spec.table_settings())


def load_table(spec: Dataset | TableSource, *, data_dir: str | os.PathLike | None = "data"
               ) -> pd.DataFrame:
    """The observation table (:mod:`bcead.obs`) of a dataset spec or a table source, with the
    recording's odometry where it has one (``table.attrs["odometry"]``,
    :func:`bcead.odometry.of`; libRSF files with ``odom3`` records, ``table.odometry``).

    Raises
    ------
    InputError
        A file is missing or malformed, or the files do not suffice for the format.
    """
    source = spec if isinstance(spec, TableSource) else TableSource.of(spec, data_dir)
    from bcead.io.sniff import resolve_format

    _reject_binary(source)
    fmt = resolve_format(source.obs, source.format)
    if fmt not in BUILDERS:
        raise InputError(source.obs, f"no table builder for format '{fmt}'; known: "
                                     f"{sorted(BUILDERS)}")
    table = BUILDERS[fmt](dataclasses.replace(source, format=fmt))
    return in_window(table, source.settings.window_s, source.obs)


def in_window(table: pd.DataFrame, window_s: tuple[float, float] | None,
              source: str | None = None) -> pd.DataFrame:
    """The rows of ``table`` whose epoch lies in ``[start, end)`` seconds after its first epoch
    (``window_s``, :class:`~bcead.model.settings.ObservationSettings`; offsets to the
    microsecond), epochs renumbered from 0; all rows for None."""
    if window_s is None:
        return table
    from bcead.obs import time_seconds

    t = time_seconds(table)
    offset = (t - t.min()).round(6)  # microseconds: 10.2 - 10.0 is 0.2, not 0.19999...
    kept = table[(offset >= window_s[0]) & (offset < window_s[1])].reset_index(drop=True)
    if kept.empty:
        raise InputError(source, f"table.window_s {list(window_s)}: no epoch lies in the window "
                                 f"(the file spans {float(offset.max()):.3f} s)")
    if "epoch" in kept.columns:
        kept["epoch"] -= kept["epoch"].min()
    return kept


def _reject_binary(source: TableSource) -> None:
    """A binary file given for a text file is named before any reader sees it."""
    from bcead.files.text import reject_binary

    for path, what in ((source.obs, "an observation file (RINEX, .gtsam, smartLoc)"),
                       (source.nav, "a RINEX navigation file"), (source.sp3, "an SP3 file"),
                       *((dcb, "a CODE DCB file") for dcb in source.dcb)):
        if path is not None:
            reject_binary(path, what)


def _rinex(source: TableSource) -> pd.DataFrame:
    from bcead.io.dcb import read_dcb_files
    from bcead.io.nav import read_nav
    from bcead.io.rinex_obs import read_obs
    from bcead.io.sp3 import read_sp3
    from bcead.model.build import build_table
    from bcead.model.ephemeris import BroadcastEphemeris, PreciseEphemeris

    if source.nav is None and source.sp3 is None:
        raise InputError(source.obs, "a RINEX observation file needs --nav and/or --sp3 "
                                     "ephemerides (a dataset's files.nav / files.sp3)")
    s = source.settings
    if s.apriori_source() == "nominal" and s.nominal is None:
        raise InputError(None, "--apriori nominal needs --nominal X,Y,Z (a dataset's nominal)")
    nav = read_nav(source.nav) if source.nav else None
    eph = PreciseEphemeris(read_sp3(source.sp3)) if source.sp3 else BroadcastEphemeris(nav)
    dcb = read_dcb_files(source.dcb)
    raw = read_obs(source.obs, systems=list(s.systems), second_frequency=s.iono == "iono_free")
    return build_table(raw, eph, nav=nav, dcb=dcb, settings=s)


def _gtsam(source: TableSource) -> pd.DataFrame:
    from bcead.io.gtsam_text import AUTHORS_NOMINAL_ECEF, gtsam_to_table, read_gtsam_rows

    nominal = source.settings.nominal or AUTHORS_NOMINAL_ECEF
    return gtsam_to_table(read_gtsam_rows(source.obs), nominal, source=source.obs)


def _smartloc(source: TableSource) -> pd.DataFrame:
    from bcead.io.smartloc import read_smartloc_input
    from bcead.model.build import complete_smartloc
    from bcead.odometry import attach

    s = source.settings
    raw, odometry = read_smartloc_input(source.obs)
    table = complete_smartloc(raw, elevation_mask_deg=s.mask_for("smartloc"), spp=s.spp)
    return attach(table, odometry if s.odometry else None)


BUILDERS: dict[str, Callable[[TableSource], pd.DataFrame]] = {
    "rinex": _rinex, "gtsam": _gtsam, "smartloc": _smartloc}
"""The table builder of each observation format."""
