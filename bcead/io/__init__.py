"""Readers of observation, ephemeris and reference files, and atomic output helpers.

:func:`load_table` (:mod:`bcead.io.table`) is the one path from files to an observation table.
"""

from bcead.io.table import TableSource, load_table

__all__ = ["TableSource", "load_table"]
