"""Readers and writers of the file formats: RINEX observation / navigation, SP3, CODE DCB, the
authors' ``.gtsam`` text, libRSF (smartLoc, Chemnitz City, UrbanNav) and reference trajectories.

Each format module reads a file into a frame or a small data object and raises
:class:`bcead.errors.InputError` naming the file and line; the file plumbing (atomic writes,
compressed text) is :mod:`bcead.files`, and :func:`bcead.ingest.load_table` is the one path from
files to an observation table.
"""
