"""File-level replay: read the inputs, simulate, write every output (RINEX, labels, .gtsam).

Every file a replay writes is meant to be named so that what is derived from it can say
"replay" (e.g. ``replay_drive_1_lq.19O``); the RINEX header's comment lines say SIMULATED.
"""

from __future__ import annotations

import logging
from dataclasses import replace
from os import PathLike
from pathlib import Path

import numpy as np

from bcead.constants import SECONDS_PER_WEEK
from bcead.errors import InputError
from bcead.io.dcb import read_dcb_files
from bcead.io.gtsam_text import write_gtsam
from bcead.io.nav import read_nav
from bcead.io.nav_writer import write_rinex2_nav
from bcead.io.rinex_obs import write_rinex2_obs
from bcead.io.sp3 import read_sp3
from bcead.model.ephemeris import BroadcastEphemeris, PreciseEphemeris
from bcead.replay.demo import make_demo
from bcead.replay.scenario import Replay, ReplayOptions, Trajectory, simulate
from bcead.replay.writers import (
    gtsam_rows,
    rinex_header,
    rinex_layout,
    write_labels,
    write_truth_xyz,
)

log = logging.getLogger(__name__)


def nav_week(nav) -> int:
    """GPS week of the navigation file's median time of clock."""
    toc = nav.dataset["time"].to_numpy().astype("datetime64[s]")
    seconds = (toc - np.datetime64("1980-01-06T00:00:00", "s")) / np.timedelta64(1, "s")
    return int(np.floor(np.median(seconds) / SECONDS_PER_WEEK))


def load_dcb(paths) -> dict | None:
    """``{kind: {sat: ns}}`` from CODE DCB files (None when no file is given)."""
    if not paths:
        return None
    return {table.kind: dict(table) for table in read_dcb_files(paths)}


def load_trajectory(reference: str | PathLike, week: int) -> Trajectory:
    """The reference trajectory (``sow X Y Z`` file) as a :class:`Trajectory`."""
    from bcead.io.truth import read_reference

    frame = read_reference(reference, fmt="xyz")
    if len(frame) < 2:
        raise InputError(reference, "the reference trajectory needs at least two epochs")
    tow = frame["tow"].to_numpy(float)
    if np.any(np.diff(tow) <= 0):
        raise InputError(reference, "reference time stamps must increase strictly")
    wk = int(frame["week"].iloc[0]) if "week" in frame.columns else week
    return Trajectory(wk, tow, frame[["x", "y", "z"]].to_numpy(float))


def write_outputs(replay: Replay, *, out, labels, eph_model, nav, dcb=None, gtsam=None,
                  gtsam_ss=None, marker: str = "REPLAY") -> None:
    """Write the RINEX file, the labels and the optional ``.gtsam`` files of a replay."""
    write_rinex2_obs(replay.observations, out, header=rinex_header(replay, marker=marker),
                     **rinex_layout(replay.options))
    if labels is not None:
        write_labels(replay, labels)
    if gtsam is not None:
        write_gtsam(gtsam_rows(replay, eph_model, nav, dcb=dcb), gtsam)
    if gtsam_ss is not None:
        write_gtsam(gtsam_rows(replay, eph_model, nav, dcb=dcb, with_ss=True), gtsam_ss)


def replay_drive(*, reference, nav_path, out, labels=None, sp3_path=None, dcb_paths=(),
                 variant: str = "lq", seed: int = 0, gtsam=None, gtsam_ss=None,
                 options: ReplayOptions | None = None) -> Replay:
    """Replay a reference trajectory over real ephemerides and write the outputs.

    Parameters
    ----------
    reference : path
        Reference trajectory (``sow X Y Z``, GPS seconds of week, ECEF m).
    nav_path : path
        RINEX navigation file of the day (the receiver's ephemeris, Klobuchar coefficients).
    out : path
        RINEX 2.11 observation file to write.
    labels : path, optional
        Parquet file of per-measurement labels.
    sp3_path : path, optional
        Precise orbits/clocks: the satellites' truth, and the ``.gtsam`` converter's ephemeris.
    dcb_paths : sequence of paths
        CODE P1-C1 / P1-P2 DCB files (true code biases and ``c1Del``).
    variant : {"lq", "hq"}
    seed : int
    gtsam, gtsam_ss : path, optional
        ``.gtsam`` and ``_w_ss.gtsam`` files to write.
    options : ReplayOptions, optional
        Model parameters (the variant argument overrides its ``variant``).
    """
    nav = read_nav(nav_path)
    precise = PreciseEphemeris(read_sp3(sp3_path)) if sp3_path else None
    dcb = load_dcb(dcb_paths)
    trajectory = load_trajectory(reference, nav_week(nav))
    opts = replace(options or ReplayOptions(), variant=variant)
    replay = simulate(trajectory, nav, precise=precise, dcb=dcb, seed=seed, options=opts)
    write_outputs(replay, out=out, labels=labels, eph_model=precise or BroadcastEphemeris(nav),
                  nav=nav, dcb=dcb, gtsam=gtsam, gtsam_ss=gtsam_ss,
                  marker=Path(reference).stem.upper()[:60])
    return replay


def replay_demo(*, out, nav_out, reference_out, labels=None, variant: str = "lq",
                seed: int = 0, gtsam=None, gtsam_ss=None,
                options: ReplayOptions | None = None) -> Replay:
    """Write the demo's navigation file and truth, then replay it exactly like a drive.

    The navigation file is read back with :func:`bcead.io.nav.read_nav`, so the satellites come
    from the written file; the trajectory is rounded to the truth file's precision (0.01 ms,
    0.1 mm), so the truth file is exactly the trajectory that was replayed.
    """
    demo = make_demo(seed)
    write_rinex2_nav(demo.nav_records, nav_out, ion_alpha=demo.ion_alpha,
                     ion_beta=demo.ion_beta, leap_seconds=18,
                     comments=("bcead demo: SYNTHETIC constellation (nominal elements)",))
    trajectory = Trajectory(demo.trajectory.week, np.round(demo.trajectory.tow, 5),
                            np.round(demo.trajectory.pos, 4))
    write_truth_xyz(trajectory, reference_out)
    nav = read_nav(nav_out)
    opts = replace(options or ReplayOptions(), variant=variant)
    replay = simulate(trajectory, nav, seed=seed, options=opts)
    write_outputs(replay, out=out, labels=labels, eph_model=BroadcastEphemeris(nav), nav=nav,
                  gtsam=gtsam, gtsam_ss=gtsam_ss, marker="DEMO")
    return replay
