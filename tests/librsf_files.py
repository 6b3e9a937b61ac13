"""Small files in each libRSF urban-dataset format, generated from a known drive.

A receiver drives east at 5 m/s near Berlin with a clock that drifts and one clock offset per
further system; the satellites sit at fixed elevations and azimuths about it. The pseudoranges
are the exact ranges in the receive-time frame plus the clocks, and the satellite positions are
written in the transmit-time frame (as libRSF's files hold them), so a reader plus
:func:`bcead.model.build.complete_smartloc` must recover the drive to the millimetre.
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from bcead.model.geometry import sagnac_rotate

C_LIGHT = 299792458.0
START = np.array([3785108.1107158, 899901.49390314, 5037234.4571748])
SYSTEM_BITS = {"G": 1, "S": 2, "R": 4, "E": 8, "J": 16, "C": 32}
SYSTEM_OFFSET_M = {"G": 0.0, "R": 31.0, "E": -12.0, "C": 55.0, "J": 4.0, "S": -20.0}
# (system, id, elevation deg, azimuth deg, C/N0 dB-Hz): enough of every system for its clock
SATELLITES = [("G", 5, 62.0, 40.0, 47), ("G", 12, 35.0, 130.0, 41), ("G", 17, 20.0, 250.0, 33),
              ("G", 24, 48.0, 310.0, 44), ("G", 30, 15.0, 190.0, 30),
              ("R", 3, 55.0, 80.0, 45), ("R", 14, 28.0, 210.0, 36),
              ("E", 11, 50.0, 160.0, 43), ("E", 26, 25.0, 20.0, 35),
              ("C", 6, 40.0, 280.0, 39), ("C", 21, 60.0, 230.0, 46),
              ("J", 193, 70.0, 170.0, 48), ("J", 195, 33.0, 105.0, 40),
              ("S", 120, 30.0, 200.0, 41), ("S", 126, 22.0, 140.0, 38)]


@dataclass(frozen=True)
class Drive:
    """What a generated file holds: epoch times, receiver positions, C/N0 written or not."""

    times: np.ndarray
    positions: np.ndarray
    satellites: list[tuple[str, int, float, float, int]]


def _enu_to_ecef(origin: np.ndarray) -> np.ndarray:
    x, y, z = origin
    lat, lon = np.arctan2(z, np.hypot(x, y)), np.arctan2(y, x)
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    return np.array([[-so, -sl * co, cl * co], [co, -sl * so, cl * so], [0.0, cl, sl]])


def drive(epochs: int = 6, systems: str = "GREJCS", rate_hz: float = 5.0,
          speed_m_s: float = 5.0) -> Drive:
    """The receiver trajectory (east at ``speed_m_s``) and the satellites of ``systems``."""
    times = np.round(np.arange(epochs) / rate_hz, 6)
    east = _enu_to_ecef(START)[:, 0]
    positions = START + np.outer(speed_m_s * times, east)
    return Drive(times, positions, [s for s in SATELLITES if s[0] in systems])


def _satellite(rx: np.ndarray, elevation: float, azimuth: float, t: float) -> np.ndarray:
    e, a = np.radians(elevation + 0.01 * t), np.radians(azimuth + 0.02 * t)
    up = _enu_to_ecef(START) @ np.array([np.cos(e) * np.sin(a), np.cos(e) * np.cos(a),
                                         np.sin(e)])
    return rx + 2.1e7 * up


def pseudorange_lines(d: Drive, record: str = "pseudorange3", cn0: bool = True,
                      other: str | None = "odom3") -> list[str]:
    """Input-file lines: per epoch an ``other`` record (odom3 / imu / None) and the ranges."""
    lines = []
    for k, (t, rx) in enumerate(zip(d.times, d.positions, strict=True)):
        if other is not None:
            lines.append(f"{other} {t:.14g} 5 0 0 0 0 0.01 0.0025 0.0009 0.0009 4e-06 4e-06 "
                         "4e-06")
        clock = 1.5e3 + 20.0 * t
        for system, sat_id, elevation, azimuth, snr in d.satellites:
            sat = _satellite(rx, elevation, azimuth, t)
            rho = float(np.linalg.norm(sat - rx))
            in_file = sagnac_rotate(sat[None, :], np.array([-rho / C_LIGHT]))[0]
            pseudorange = rho + clock + SYSTEM_OFFSET_M[system]
            lines.append(f"{record} {t:.14g} {pseudorange:.6f} {16 + k % 3} {in_file[0]:.6f} "
                         f"{in_file[1]:.6f} {in_file[2]:.6f} {sat_id} {SYSTEM_BITS[system]} "
                         f"{elevation + 0.01 * t:.6f} {snr if cn0 else 0}")
    return lines


def truth_lines(d: Drive) -> list[str]:
    """Ground-truth ``point3`` lines (covariance filled with zeros)."""
    return [f"point3 {t:.14g} {x:.7f} {y:.7f} {z:.7f} 0 0 0 0 0 0 0 0 0"
            for t, (x, y, z) in zip(d.times, d.positions, strict=True)]


def write(path: Path, lines: list[str]) -> Path:
    """Write ``lines`` with the trailing blanks libRSF's files carry."""
    path.write_text("".join(f"{line}            \n" for line in lines), encoding="ascii")
    return path


def write_zip(path: Path, members: dict[str, list[str]]) -> Path:
    """A zip archive of text members (name -> lines), as UrbanNav's."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, lines in members.items():
            archive.writestr(name, "".join(f"{line}\n" for line in lines))
    return path
