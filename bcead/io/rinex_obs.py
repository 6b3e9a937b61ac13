"""RINEX 2.x / 3.x observation files -> raw observation frame (one row per epoch x satellite).

Reading is split in three steps. Decompression (gzip, bzip2, zip, Unix ``.Z``, Hatanaka) is
georinex's ``opener``. The header and the body structure are validated here
(:mod:`bcead.io.rinex_obs_header`, :mod:`bcead.io.rinex_obs_scan`), because georinex silently
skips or misaligns what it cannot read. Then georinex's RINEX 2 reader parses the observation
fields of the validated records, handed over verbatim in a compact RINEX 2 layout, chunk by
chunk (:mod:`bcead.io.rinex_obs_transcode` says why: its RINEX 3 reader costs ~12 ms per epoch).

Epoch times come from this module's own exact parse (integer 100-ns ticks; georinex truncates
to micro- or milliseconds), shifted to GPS time. Signal strength is the ``S`` observation of the
chosen signal in dB-Hz, else that of another tracking mode of the band (e.g. ``S1P`` for
``1C``); where neither exists, the RINEX signal-strength digit (SSI, 1-9) of the phase (else of
the code) is mapped to dB-Hz by the midpoints of the RINEX 3 table: ``snr = 6 * SSI + 3``
(1: < 12, 2: 12-17, ..., 9: >= 54 dB-Hz), and such rows are marked ``snr_from_ssi``: the digit
is coarse (a whole file of 57 dB-Hz is common), so the table builder leaves their C/N0 unknown
unless asked (``table.cn0_from_ssi``, :mod:`bcead.model.settings`).
"""

from __future__ import annotations

import codecs
import io
import logging
import warnings
from os import PathLike
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.errors import InputError
from bcead.io.gpstime import to_gps_ticks, week_tow
from bcead.io.rinex_obs_header import SYSTEMS, ObsHeader, parse_header
from bcead.io.rinex_obs_scan import Body, scan_body
from bcead.io.rinex_obs_signals import (
    GPS_L2_HZ,
    choose_signals,
    second_frequency_types,
    wavelengths,
)
from bcead.io.rinex_obs_transcode import (
    FIELDS,
    Selection,
    compact_records,
    compact_text,
    select_fields,
    slot_groups,
)
from bcead.io.rinex_obs_write import write_rinex2_obs
from bcead.obs import C_LIGHT

__all__ = ["RAW_COLUMNS", "SECOND_FREQUENCY_COLUMNS", "read_obs", "write_rinex2_obs"]

log = logging.getLogger(__name__)

RAW_COLUMNS = ("week", "tow", "system", "prn", "sat", "pseudorange", "phase", "doppler", "snr",
               "lli", "epoch_flag", "wavelength", "snr_from_ssi")
"""Columns of the raw frame returned by :func:`read_obs`, in order."""

SECOND_FREQUENCY_COLUMNS = ("pseudorange_p1", "pseudorange_2", "l2_civil", "phase_2", "lli_2",
                            "wavelength_2")
"""Columns :func:`read_obs` adds with ``second_frequency=True`` (GPS; NaN elsewhere): the L1
P(Y) code (m), the L2 code (m: P(Y) where the file has it, else L2C, ``l2_civil`` True), the L2
phase (m), its loss-of-lock indicator and wavelength (m)."""

CHUNK_EPOCHS = 3000
"""Epochs handed to georinex per call (bounds its preallocated arrays)."""


def read_obs(path: str | PathLike, *, systems: str | list[str] | None = None,
             second_frequency: bool = False) -> pd.DataFrame:
    """Read a RINEX 2.x or 3.x observation file (plain or compressed) into a raw frame.

    Parameters
    ----------
    path : str or PathLike
        The observation file (``.obs``, ``.YYo``, ``.rnx``, ``.crx``, optionally ``.gz``, ``.Z``,
        ``.bz2``, ``.zip``).
    systems : str or list of str, optional
        System letters to keep (e.g. ``"G"`` or ``["G", "E"]``); default all.
    second_frequency : bool, default=False
        Also read the GPS L1 P(Y) code and the L2 code and phase
        (:data:`SECOND_FREQUENCY_COLUMNS`; RINEX 2 ``P1 P2 C2 L2``, RINEX 3 ``C1W C2W C2L L2W``
        and their alternatives, :func:`bcead.io.rinex_obs_signals.second_frequency_types`),
        which the ionosphere-free combination needs.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`RAW_COLUMNS`: GPS ``week`` and ``tow`` (s), ``system`` letter, ``prn``,
        ``sat`` (e.g. ``G05``), L1-band ``pseudorange`` (m), ``phase`` (cycles x wavelength, m;
        NaN where absent or the wavelength is unknown, e.g. GLONASS without frequency channel),
        ``doppler`` (Hz), ``snr`` (dB-Hz), ``lli`` (0 if blank), ``epoch_flag`` (0 or 1),
        ``wavelength`` (m) and ``snr_from_ssi`` (True where ``snr`` is the signal-strength
        digit's ``6 SSI + 3``, the file having no S observation there). Rows are sorted by
        time, system, prn; a row exists where at least one of the four observables is
        present. ``attrs``: ``source``, ``version``, ``approx_position`` (ECEF m or None),
        ``interval`` (s or None), ``receiver``, ``time_system`` (of the file; the frame is in
        GPS time), ``signals`` (per system), ``snr_from_ssi`` (the count of such rows),
        ``format`` (``"rinex"``) and, with ``second_frequency``, ``second_signals`` (the GPS
        types read into the fields ``P1 P2 C2 L2``, None where the file has none) and
        ``gps_types`` (the file's GPS observation types).

    Raises
    ------
    InputError
        Anything malformed, with the file, line and what was expected.

    Examples
    --------
    A file of georinex's test data (``tests/data/georinex/demo.10o``)::

        raw = read_obs("demo.10o", systems="G")
        raw[["tow", "sat", "pseudorange"]].head(1)
    """
    path = Path(path)
    keep = _systems(systems)
    lines = _read_lines(path)
    header = parse_header(lines, path)
    body = scan_body(lines, header, path)
    present = set(np.unique(body.sats.astype("U1")).tolist())
    signals = choose_signals(header, [s for s in keep if s in present], path)
    second = {system: second_frequency_types(header, system) for system in signals} \
        if second_frequency else None
    frames = []
    for start in range(0, len(body), CHUNK_EPOCHS):
        chunk = range(start, min(start + CHUNK_EPOCHS, len(body)))
        frames += _read_chunk(lines, header, body, chunk, signals, second, path)
    raw = _assemble(frames, header, path, second is not None)
    raw.attrs = {"source": path.name, "format": "rinex", "version": header.version,
                 "approx_position": header.approx_position, "interval": header.interval,
                 "receiver": header.receiver, "time_system": header.time_system,
                 "signals": dict(signals), "snr_from_ssi": int(raw["snr_from_ssi"].sum())}
    if second is not None:
        raw.attrs["second_signals"] = second.get("G", second_frequency_types(header, "G"))
        raw.attrs["gps_types"] = list(header.types_for("G"))
    if raw.attrs["snr_from_ssi"]:
        log.info("%s: no S (C/N0) observation for %d of %d records: their snr is the "
                 "signal-strength digit's 6 SSI + 3 dB-Hz (snr_from_ssi)", path,
                 raw.attrs["snr_from_ssi"], len(raw))
    if raw.empty:
        log.warning("%s: no observations of systems %s", path, "".join(keep))
    return raw


def _systems(systems: str | list[str] | None) -> str:
    if systems is None:
        return SYSTEMS
    letters = "".join(systems).upper()
    unknown = sorted(set(letters) - set(SYSTEMS))
    if unknown or not letters:
        raise InputError(None, f"systems {unknown or letters!r}: expected letters of {SYSTEMS}")
    return letters


def _read_lines(path: Path) -> list[str]:
    from georinex.rio import opener

    if not path.is_file():
        raise FileNotFoundError(2, "No such file", str(path))
    if path.stat().st_size == 0:
        raise InputError(path, "file is empty; expected a RINEX observation header")
    from bcead.files.compressed import compression_of

    with path.open("rb") as stream:
        start = stream.read(80)
    if compression_of(path) is None and b"COMPACT RINEX" not in start:
        # plain text: replace (not drop, as georinex's opener does) non-ASCII bytes, so a
        # stray byte cannot shift the fixed columns unnoticed; a UTF-8 byte-order mark is no text
        data = path.read_bytes().removeprefix(codecs.BOM_UTF8)
        return data.decode("ascii", errors="replace").splitlines()
    try:
        with opener(path) as stream:
            text = stream.read()
    except Exception as exc:  # georinex, gzip, zipfile, hatanaka, ncompress raise many types
        raise InputError(path, f"cannot read or decompress the file "
                               f"({type(exc).__name__}: {exc})") from None
    return text.splitlines()


def _read_chunk(lines: list[str], header: ObsHeader, body: Body, chunk: range,
                signals: dict[str, str], second: dict | None, path: Path
                ) -> list[pd.DataFrame]:
    in_chunk = (body.sat_epoch >= chunk.start) & (body.sat_epoch < chunk.stop)
    system_of = body.sats.astype("U1")
    frames = []
    for system, signal in signals.items():
        selection = select_fields(header, system, signal, (second or {}).get(system))
        candidates = np.flatnonzero(in_chunk & (system_of == system))
        for group in slot_groups(body.sats[candidates]):
            records = candidates[np.isin(body.sats[candidates], group)]
            rows = compact_records(lines, header, body, records, selection)
            epoch_of = body.sat_epoch[records] - chunk.start
            slot = np.searchsorted(group, body.sats[records]) + 1
            text = compact_text(rows, epoch_of, slot, selection.fields)
            dataset = _georinex(text, body, records, path)
            frames.append(_long_rows(dataset, body, chunk.start, group, selection, header,
                                     second is not None))
    return frames


def _georinex(text: str, body: Body, records: np.ndarray, path: Path):
    import georinex

    try:
        with warnings.catch_warnings():
            # one xarray FutureWarning per merged block, numpy warnings on 1-epoch intervals
            warnings.simplefilter("ignore", FutureWarning)
            warnings.simplefilter("ignore", RuntimeWarning)
            return georinex.load(io.StringIO(text), use={"G"}, useindicators=True,
                                 meas=None, fast=False)
    except Exception as exc:  # georinex raises bare ValueError/IndexError/KeyError
        span = f"{body.line[body.sat_epoch[records[0]]] + 1}-" \
               f"{body.line[body.sat_epoch[records[-1]]] + 1}"
        raise InputError(path, f"georinex could not parse the observations of the epochs at "
                               f"lines {span} ({type(exc).__name__}: {exc})") from None


def _long_rows(dataset, body: Body, epoch0: int, group: np.ndarray, selection: Selection,
               header: ObsHeader, dual: bool) -> pd.DataFrame:
    if "time" not in dataset.coords or dataset.sizes.get("time", 0) == 0:
        return pd.DataFrame()
    shape = (dataset.sizes["time"], dataset.sizes["sv"])

    def values(field: str, suffix: str = "") -> np.ndarray:
        name = field + suffix
        data = dataset[name].values if name in dataset else np.full(shape, np.nan)
        code = selection.codes[FIELDS.index(field)]
        if suffix or code is None:
            return data
        scale = header.scale_factor.get((selection.system, code),
                                        header.scale_factor.get((selection.system, "*"), 1))
        return data / scale

    code, phase, doppler = values("C1"), values("L1"), values("D1")
    strength, band_strength = values("S1"), values("S2")
    present = (np.isfinite(code) | np.isfinite(phase) | np.isfinite(doppler)
               | np.isfinite(strength))
    ti, si = np.nonzero(present)
    seconds = (dataset.time.values.astype("datetime64[ms]") - np.datetime64("2000-01-01", "ms"))
    epoch = epoch0 + np.rint(seconds / np.timedelta64(1, "s")).astype(np.int64)
    slot = np.char.lstrip(dataset.sv.values.astype("U3"), "G").astype(np.int64)
    phase_ssi, code_ssi = values("L1", "ssi"), values("C1", "ssi")
    ssi = np.where(np.isfinite(phase_ssi), phase_ssi, code_ssi)
    measured = np.where(np.isfinite(strength), strength, band_strength)
    from_ssi = _ssi_to_dbhz(ssi)
    snr = np.where(np.isfinite(measured), measured, from_ssi)
    out = pd.DataFrame({
        "ticks": body.ticks[epoch][ti], "flag": body.flag[epoch][ti],
        "sat": group[slot - 1][si], "pseudorange": code[ti, si], "cycles": phase[ti, si],
        "doppler": doppler[ti, si], "snr": snr[ti, si],
        "lli": np.nan_to_num(values("L1", "lli")[ti, si], nan=0.0),
        "snr_from_ssi": (~np.isfinite(measured) & np.isfinite(from_ssi))[ti, si]})
    if dual:
        p2, c2 = values("P2"), values("C2")
        out["pseudorange_p1"] = values("P1")[ti, si]
        out["pseudorange_2"] = np.where(np.isfinite(p2), p2, c2)[ti, si]
        out["l2_civil"] = (~np.isfinite(p2) & np.isfinite(c2))[ti, si]
        out["cycles_2"] = values("L2")[ti, si]
        out["lli_2"] = np.nan_to_num(values("L2", "lli")[ti, si], nan=0.0)
    return out


def _ssi_to_dbhz(ssi: np.ndarray) -> np.ndarray:
    """RINEX signal-strength digit 1-9 -> dB-Hz, midpoints of the RINEX 3 table (6 n + 3)."""
    with np.errstate(invalid="ignore"):
        return np.where((ssi >= 1) & (ssi <= 9), 6.0 * ssi + 3.0, np.nan)


def _assemble(frames: list[pd.DataFrame], header: ObsHeader, path: Path,
              dual: bool) -> pd.DataFrame:
    frames = [f for f in frames if not f.empty]
    if not frames:
        return _empty(dual)
    rows = pd.concat(frames, ignore_index=True)
    try:
        gps = to_gps_ticks(rows["ticks"].to_numpy(), header.time_system, header.leap_seconds)
    except ValueError as exc:
        raise InputError(path, str(exc)) from None
    week, tow = week_tow(gps)
    sat = rows["sat"].to_numpy().astype("U3")
    system = sat.astype("U1")
    digits = np.frombuffer(sat.astype("S3").tobytes(), dtype=np.uint8).reshape(-1, 3)
    prn = ((digits[:, 1] - 48) * 10 + digits[:, 2] - 48).astype(np.int16)
    wavelength = wavelengths(header, system, prn)
    half = np.isin(sat, sorted(header.l1_half_cycle)) | ("*" in header.l1_half_cycle)
    if half.any():
        log.warning("%s: L1 wavelength factor 2 (half cycles) for %s: phase set to NaN", path,
                    sorted(set(sat[half])))
        wavelength = np.where(half, np.nan, wavelength)
    out = pd.DataFrame({
        "week": week, "tow": tow, "system": system.astype(object), "prn": prn,
        "sat": sat.astype(object),
        "pseudorange": rows["pseudorange"].to_numpy(float),
        "phase": rows["cycles"].to_numpy(float) * wavelength,
        "doppler": rows["doppler"].to_numpy(float), "snr": rows["snr"].to_numpy(float),
        "lli": rows["lli"].to_numpy().astype(np.int8),
        "epoch_flag": rows["flag"].to_numpy().astype(np.int8), "wavelength": wavelength,
        "snr_from_ssi": rows["snr_from_ssi"].to_numpy(bool)})
    if dual:
        _second_frequency(out, rows, header, sat, path)
    order = np.lexsort((prn, system, gps))
    return out.iloc[order].reset_index(drop=True)


def _second_frequency(out: pd.DataFrame, rows: pd.DataFrame, header: ObsHeader, sat: np.ndarray,
                      path: Path) -> None:
    """The :data:`SECOND_FREQUENCY_COLUMNS` of GPS rows (L2 phase NaN at wavelength factor 2)."""
    gps = out["system"].to_numpy(object) == "G"
    wavelength_2 = np.where(gps, C_LIGHT / GPS_L2_HZ, np.nan)
    half = np.isin(sat, sorted(header.l2_half_cycle)) | ("*" in header.l2_half_cycle)
    if (half & gps).any():
        log.warning("%s: L2 wavelength factor 2 (half cycles) for %s: L2 phase set to NaN", path,
                    sorted(set(sat[half & gps])))
        wavelength_2 = np.where(half, np.nan, wavelength_2)
    for name in ("pseudorange_p1", "pseudorange_2"):
        out[name] = np.where(gps, rows[name].to_numpy(float), np.nan)
    out["l2_civil"] = rows["l2_civil"].to_numpy(bool) & gps
    out["phase_2"] = rows["cycles_2"].to_numpy(float) * wavelength_2
    out["lli_2"] = rows["lli_2"].to_numpy().astype(np.int8)
    out["wavelength_2"] = wavelength_2


def _empty(dual: bool = False) -> pd.DataFrame:
    dtypes = {"week": "int32", "tow": "float64", "system": object, "prn": "int16", "sat": object,
              "lli": "int8", "epoch_flag": "int8", "snr_from_ssi": "bool", "l2_civil": "bool",
              "lli_2": "int8"}
    columns = RAW_COLUMNS + (SECOND_FREQUENCY_COLUMNS if dual else ())
    return pd.DataFrame({c: pd.Series([], dtype=dtypes.get(c, "float64")) for c in columns})

