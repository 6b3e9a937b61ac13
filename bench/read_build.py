"""Benchmark: read a 30-minute 10 Hz single-frequency RINEX file and build its table.

The file is generated first: GPS L1 observations synthesised with bcead's own measurement model
(brdc.18n orbits and clocks, Klobuchar, Saastamoinen, receiver clock drift, noise) along a
2.5-km loop around the WVU nominal point on 2018-12-21, written with
:func:`bcead.io.rinex_obs.write_rinex2_obs`. Then ``read_obs`` + ``build_table`` are timed
(the acceptance limit is 60 s on this machine): the reader alone (``read_s``) and the whole path
from the file to the table, :func:`bcead.ingest.load_table` (``read_build_s``; ``build_s`` is their
difference). The navigation file comes from the data mirror or the pinned download
(:func:`bench.data.public_file`).

Usage::

    python -m bench.read_build [--json FILE] [--minutes 30] [--rate 10] [--keep DIR]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.constants import C_LIGHT, GPS_L1_WAVELENGTH, SECONDS_PER_WEEK
from bcead.ingest import TableSource, load_table
from bcead.io.nav import read_nav
from bcead.io.rinex_obs import read_obs, write_rinex2_obs
from bcead.model.atmosphere import klobuchar, tropo_slant
from bcead.model.ephemeris import BroadcastEphemeris
from bcead.model.geometry import elevation_azimuth, geodetic, shapiro_delay, transmit_geometry
from bench.data import public_file
from bench.timing import emit

NOMINAL = np.array([856514.1467, -4843013.0689, 4047939.8237])
WEEK, START_TOW = 2032, 498000.0
LIMIT_S = 60.0


def route(tow: np.ndarray) -> np.ndarray:
    """ECEF positions of a 400-m-radius loop at 10 m/s after 60 s parked, m."""
    lat, lon, _ = (v[0] for v in geodetic(NOMINAL))
    phi, lam = np.radians(lat), np.radians(lon)
    east = np.array([-np.sin(lam), np.cos(lam), 0.0])
    north = np.array([-np.sin(phi) * np.cos(lam), -np.sin(phi) * np.sin(lam), np.cos(phi)])
    moving = np.clip(tow - tow[0] - 60.0, 0.0, None)
    angle = 10.0 * moving / 400.0
    return (NOMINAL + np.outer(400.0 * np.sin(angle), east)
            + np.outer(400.0 * (1.0 - np.cos(angle)), north))


def synthesize(eph, nav, tow: np.ndarray, seed: int = 0) -> pd.DataFrame:
    """Raw GPS L1 observations (read_obs layout) along :func:`route`, with noise."""
    rng = np.random.default_rng(seed)
    sats = np.asarray(eph.satellites, dtype=object)
    n_sat = len(sats)
    clock = 1e-4 + 5e-9 * (tow - tow[0])                         # s
    rx = np.repeat(route(tow), n_sat, axis=0)
    sat = np.tile(sats, len(tow))
    t_true = np.repeat(WEEK * SECONDS_PER_WEEK + tow - clock, n_sat)
    geo = transmit_geometry(eph, sat, t_true, rx)
    el, az = elevation_azimuth(rx, geo.sat_pos)
    keep = geo.valid & (el > 10.0)
    lat, lon, h = geodetic(rx)
    stamp = np.repeat(tow, n_sat)
    iono = klobuchar(nav.ion_alpha, nav.ion_beta, lat, lon, el, az, stamp)
    tropo = tropo_slant(lat, h, el, 355)
    geometric = (geo.range_m + C_LIGHT * np.repeat(clock, n_sat) - geo.sat_clock_m
                 + geo.relativity_m + geo.tgd_m + tropo + shapiro_delay(rx, geo.sat_pos))
    sigma = 0.3 + 0.5 / np.sin(np.radians(np.clip(el, 1.0, 90.0)))
    ambiguity = rng.integers(-10**6, 10**6, n_sat)[np.tile(np.arange(n_sat), len(tow))]
    los = (geo.sat_pos - rx) / geo.range_m[:, None]
    range_rate = np.einsum("ij,ij->i", geo.sat_vel, los)
    frame = pd.DataFrame({
        "week": WEEK, "tow": stamp, "system": "G", "prn": [int(s[1:]) for s in sat],
        "sat": sat, "pseudorange": np.round(geometric + iono + rng.normal(0, 1, len(sat))
                                            * sigma, 3),
        "phase": np.round((geometric - iono) / GPS_L1_WAVELENGTH + ambiguity
                          + rng.normal(0, 0.01, len(sat)), 3) * GPS_L1_WAVELENGTH,
        "doppler": np.round(-range_rate / GPS_L1_WAVELENGTH, 3),
        "snr": np.round(30.0 + 20.0 * np.sin(np.radians(np.clip(el, 0, 90))), 3),
        "lli": 0, "epoch_flag": 0, "wavelength": GPS_L1_WAVELENGTH})
    return frame[keep].reset_index(drop=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--json", help="write the timings to this JSON file")
    parser.add_argument("--minutes", type=float, default=30.0)
    parser.add_argument("--rate", type=float, default=10.0, help="observation rate, Hz")
    parser.add_argument("--keep", help="folder to keep the generated RINEX file in")
    args = parser.parse_args(argv)
    nav_path = public_file("shared_data/brdc.18n")
    nav = read_nav(nav_path)
    eph = BroadcastEphemeris(nav)
    tow = START_TOW + np.arange(0.0, 60.0 * args.minutes, 1.0 / args.rate)
    t0 = time.perf_counter()
    frame = synthesize(eph, nav, tow)
    t_synth = time.perf_counter() - t0
    folder = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="bcead-bench-"))
    path = folder / "bench_10hz.18o"
    t0 = time.perf_counter()
    write_rinex2_obs(frame, path, header={"approx_position": tuple(NOMINAL),
                                          "interval": 1.0 / args.rate})
    t_write = time.perf_counter() - t0
    t0 = time.perf_counter()
    raw = read_obs(path)
    t_read = time.perf_counter() - t0
    t0 = time.perf_counter()
    table = load_table(TableSource("rinex", str(path), nav=str(nav_path)))
    t_total = time.perf_counter() - t0
    result = {"epochs": len(tow), "raw_rows": len(raw), "table_rows": len(table),
              "file_mb": round(path.stat().st_size / 1e6, 1), "synthesis_s": round(t_synth, 2),
              "write_s": round(t_write, 2), "read_s": round(t_read, 2),
              "build_s": round(t_total - t_read, 2), "read_build_s": round(t_total, 2),
              "limit_s": LIMIT_S, "ok": bool(t_total < LIMIT_S)}
    if not args.keep:
        path.unlink()
        folder.rmdir()
    emit(result, args.json)
    return 0 if result["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
