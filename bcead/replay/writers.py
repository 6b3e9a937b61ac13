"""Outputs of a replay: RINEX header fields, the labels Parquet file, the truth file, and the rows
of the authors' preprocessed ``.gtsam`` layout.

``.gtsam`` rows ([BCE] examples/rnx_2_gtsam.cpp), computed about the fixed nominal point
with the authors' conventions: ``rho``, ``cb``, ``rel`` from the transmit time implied by C1
(:func:`bcead.model.geometry.transmit_geometry` with the pseudorange; SP3 when given, as the
authors' BasicModel, else broadcast), ``grav_delay`` the Shapiro delay, ``trop_slant`` GPSTk's
NeillTropModel stand-in (dry zenith ``2.29951 exp(-1.16e-4 h)`` m and wet 0.1 m with the Niell
mappings of :func:`bcead.model.atmosphere.niell_mapping`, at their hard-coded 355 m, 39.09 deg,
DOY 355), ``iono_slant`` Klobuchar from the navigation header at the nominal point (positive),
``windup`` in radians for a static antenna at the nominal point, ``satPC = 0`` (the ANTEX file is
not available), ``c1Del`` the code-bias term ``-(beta P1P2 + P1C1) c`` from the DCB files
(``c TGD`` of the broadcast message without them, as GPSTk's BasicModel sets with broadcast
ephemerides), ``break_flag`` the arc counter per satellite from 1.

Epoch-writing rules applied: the 10-deg mask at the nominal point; the 15,000-30,000 km C1
filter; arcs from the receiver's LLI and the code-minus-phase jump test (5.5 sigma, window 1500,
4 m; :func:`bcead.model.arcs.assign_arcs`); the deletion of the slip epoch and the following
31 s for a satellite already seen; epochs written only with more than 3 satellites, skipping the
first good epoch after a bad one; ``count`` over written epochs. NOT applied: the 0.11-s gap
rule. The replay's gaps are the reference's (kept by default, :mod:`bcead.replay.scenario`):
with the rule and the 31-s deletion after every slip, a gap every ~1.7 s would delete every
row but the first sightings, while the authors' real files are 4 MiB or larger (at least
~12,000 rows), so their receiver logged without these gaps. The writer therefore treats the
replay's epochs as the receiver's continuous record and cuts arcs only at its lock losses and
detected jumps.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from bcead.constants import SECONDS_PER_WEEK
from bcead.files.atomic import write_text
from bcead.files.jsonio import json_default
from bcead.files.parquet import write_parquet
from bcead.model.arcs import ArcSettings, assign_arcs
from bcead.model.atmosphere import klobuchar, niell_mapping
from bcead.model.geometry import elevation_azimuth, geodetic, shapiro_delay, transmit_geometry
from bcead.replay.observables import true_code_bias
from bcead.replay.windup import antenna_axes, sun_position_ecef, unwrap_tracks, windup_raw

GTSAM_COLUMNS = ("week", "sow", "count", "system", "prn", "range", "phase", "rho", "cb", "rel",
                 "grav_delay", "trop_slant", "iono_slant", "windup", "satPC", "satX", "satY",
                 "satZ", "break_flag", "c1Del")
NEILL_SITE = {"height": 355.0, "lat": 39.09, "doy": 355}
"""The site values hard-coded in the authors' converter ([BCE] examples/rnx_2_gtsam.cpp)."""


def rinex_header(replay, *, marker: str, comments: tuple[str, ...] = ()) -> dict:
    """Header fields for :func:`bcead.io.rinex_obs.write_rinex2_obs`."""
    bands = "L1/L2" if replay.options.dual_frequency else "L1"
    lines = (f"bcead replay ({replay.options.variant}) seed {replay.seed}",
             "SIMULATED replay of a reference trajectory", *comments)
    return {"program": "bcead-replay", "marker_name": marker, "observer": "bcead",
            "agency": "replay",
            "receiver_type": f"REPLAY GPS {bands} SDR {replay.options.variant}",
            "receiver_version": "bcead", "antenna_type": "PATCH (SIMULATED)",
            "approx_position": tuple(float(v) for v in replay.options.nominal),
            "interval": output_interval(replay.observations),
            "comments": tuple(c[:60] for c in lines)}


def output_interval(observations) -> float | None:
    """The median spacing of the written epochs (s, to the millisecond), the header's INTERVAL;
    None with fewer than two epochs."""
    t = np.unique(observations["week"].to_numpy(float) * SECONDS_PER_WEEK
                  + observations["tow"].to_numpy(float))
    return round(float(np.median(np.diff(t))), 3) if len(t) > 1 else None


def rinex_layout(options) -> dict:
    """The observation types and SSI flag of :func:`bcead.io.rinex_obs.write_rinex2_obs` for a
    replay's options (``dual_frequency``, ``signal_strength``)."""
    types = ("C1", "L1", "D1") + (("S1",) if options.signal_strength == "s1" else ())
    if options.dual_frequency:
        types += ("P1", "P2", "L2")
    return {"types": types, "ssi": options.signal_strength == "ssi"}


def write_labels(replay, path) -> None:
    """Write the per-measurement labels to Parquet atomically, with the replay's metadata."""
    frame = replay.labels.copy()
    for name in frame.columns:
        if frame[name].dtype == np.float64 and name != "tow":
            frame[name] = frame[name].astype(np.float32)  # halves the file; errors keep ~1e-5 m
    info = {"seed": replay.seed, "variant": replay.options.variant, **replay.meta}
    meta = json.dumps(info, sort_keys=True, default=json_default)
    write_parquet(frame, path, metadata={"bcead.replay": meta})


def write_truth_xyz(trajectory, path) -> None:
    """Write a trajectory as the WVU truth layout ``sow X Y Z`` (one row per epoch)."""
    rows = [f"{tow:.5f} {x:.4f} {y:.4f} {z:.4f}"
            for tow, (x, y, z) in zip(trajectory.tow, trajectory.pos, strict=True)]
    write_text(path, "\n".join(rows) + "\n")


def neill_gpstk(elevation_deg: np.ndarray) -> np.ndarray:
    """Slant delay of the authors' GPSTk NeillTropModel set-up, m (see module doc)."""
    site = NEILL_SITE
    m_h, m_w = niell_mapping(site["lat"], site["height"], elevation_deg, site["doy"])
    dry = 2.29951 * np.exp(-1.16e-4 * site["height"])
    return np.where(elevation_deg >= 3.0, dry * m_h + 0.1 * m_w, 0.0)


def gtsam_rows(replay, ephemeris, nav, *, dcb=None, with_ss: bool = False) -> pd.DataFrame:
    """The replay's observations in the authors' ``.gtsam`` layout (see module doc).

    Parameters
    ----------
    replay : bcead.replay.scenario.Replay
    ephemeris : Ephemeris
        The converter's ephemeris (precise when available, as the authors').
    nav : BroadcastNav
        Source of the Klobuchar coefficients.
    dcb : dict, optional
        ``{"P1-P2": {...}, "P1-C1": {...}}`` in ns.
    with_ss : bool
        Add the ``S1`` column (the ``_w_ss`` variant).
    """
    obs = replay.observations
    nominal = np.asarray(replay.options.nominal, dtype=float)
    t = obs["week"].to_numpy(float) * SECONDS_PER_WEEK + obs["tow"].to_numpy(float)
    code = obs["pseudorange"].to_numpy()
    ok = (code >= 1.5e7) & (code <= 3.0e7)
    sats = obs["sat"].to_numpy(object)
    geo = transmit_geometry(ephemeris, sats, t, nominal, pseudorange=code)
    el, az = elevation_azimuth(nominal, np.nan_to_num(geo.sat_pos, nan=1.0))
    ok &= geo.valid & (el >= replay.options.mask_deg)
    arcs = assign_arcs(t[ok], sats[ok], code[ok], obs["phase"].to_numpy()[ok],
                       obs["lli"].to_numpy()[ok], None,
                       ArcSettings(max_gap_s=np.inf, unstable_period_s=31.0))
    rows = np.flatnonzero(ok)[arcs.keep]
    arc = arcs.arc[arcs.keep]
    lat, lon, _ = geodetic(nominal)
    alpha = nav.ion_alpha if nav.ion_alpha is not None else np.zeros(4)
    beta = nav.ion_beta if nav.ion_beta is not None else np.zeros(4)
    frame = pd.DataFrame({
        "week": obs["week"].to_numpy()[rows], "sow": obs["tow"].to_numpy()[rows],
        "system": "GPS", "prn": obs["prn"].to_numpy()[rows], "range": code[rows],
        "phase": obs["phase"].to_numpy()[rows], "rho": geo.range_m[rows],
        "cb": geo.sat_clock_m[rows], "rel": geo.relativity_m[rows],
        "grav_delay": shapiro_delay(nominal, geo.sat_pos[rows]),
        "trop_slant": neill_gpstk(el[rows]),
        "iono_slant": klobuchar(alpha, beta, lat, lon, el[rows], az[rows],
                                obs["tow"].to_numpy()[rows]),
        "satPC": 0.0, "satX": geo.sat_pos[rows, 0], "satY": geo.sat_pos[rows, 1],
        "satZ": geo.sat_pos[rows, 2],
        "c1Del": true_code_bias(sats[rows], geo.tgd_m[rows], dcb)})
    if with_ss:
        frame.insert(7, "S1", obs["snr"].to_numpy()[rows])
    frame["windup"] = _static_windup(frame, t[rows], nominal, sats[rows])
    first_arc = frame.assign(arc=arc).groupby("prn")["arc"].transform("min").to_numpy()
    frame["break_flag"] = arc - first_arc + 1
    frame = _epoch_rules(frame)
    names = list(GTSAM_COLUMNS)
    if with_ss:
        names.insert(7, "S1")
    return frame[names].reset_index(drop=True)


def _static_windup(frame: pd.DataFrame, t: np.ndarray, nominal: np.ndarray,
                   sats: np.ndarray) -> np.ndarray:
    sat_pos = frame[["satX", "satY", "satZ"]].to_numpy()
    order = np.lexsort((t, sats.astype(str)))
    fwd, left = antenna_axes(nominal, 0.0)
    raw = windup_raw(sat_pos[order], nominal, sun_position_ecef(t[order]),
                     np.broadcast_to(fwd, sat_pos.shape), np.broadcast_to(left, sat_pos.shape))
    out = np.empty(len(t))
    out[order] = unwrap_tracks(raw, sats.astype(str)[order])
    return out


def _epoch_rules(frame: pd.DataFrame) -> pd.DataFrame:
    """Keep epochs with more than 3 satellites, skipping the first good one after a bad one."""
    frame = frame.sort_values(["sow", "prn"], kind="stable")
    sow = frame["sow"].to_numpy()
    _, inverse, counts = np.unique(sow, return_inverse=True, return_counts=True)
    good = counts > 3
    after_bad = np.r_[False, ~good[:-1]]
    written = good & ~after_bad
    count = np.cumsum(written) - 1
    keep = written[inverse]
    out = frame[keep].copy()
    out["count"] = count[inverse][keep]
    return out

