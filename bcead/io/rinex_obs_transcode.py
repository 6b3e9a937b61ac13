"""Validated observation records -> compact RINEX 2 text that georinex parses quickly.

georinex's RINEX 3 reader builds one xarray Dataset per epoch (about 12 ms each: over 200 s for
a 30-minute 10 Hz file) and its RINEX 2 reader holds PRN 1-36 only. Both versions store an
observation the same way, a 16-column field ``F14.3`` + LLI digit + SSI digit, so every record
of one system is re-laid out here as a RINEX 2 record of the fields the frame needs, in the
order ``C1 L1 D1 S1 S2`` (code, phase, Doppler and signal strength of the chosen signal, then
the signal strength of another tracking mode of the same band), and, when the second GPS
frequency is read, ``P1 P2 C2 L2`` (the L1 P(Y) code, the L2 P(Y) and civil codes, the L2
phase; :func:`bcead.io.rinex_obs_signals.second_frequency_types`), five fields per line.
Field text is copied verbatim, so georinex's RINEX 2 reader parses exactly the characters of
the file. Satellites are
relabelled ``G01..G36`` per call and epochs get synthetic whole-second times; both are mapped
back by the caller.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bcead.io.rinex_obs_header import ObsHeader
from bcead.io.rinex_obs_scan import Body

FIELDS = ("C1", "L1", "D1", "S1", "S2", "P1", "P2", "C2", "L2")
"""The RINEX 2 observation types of the compact text, in order."""
SLOTS = 36
"""Satellites per georinex call (its RINEX 2 reader holds PRN 1-36)."""
_SPACE = ord(" ")


@dataclass(frozen=True)
class Selection:
    """Which observation types of one system fill the compact fields (None: blank)."""

    system: str
    signal: str
    codes: tuple[str | None, ...]  # RINEX type per FIELDS entry, e.g. ("C1C", "L1C", ...)
    index: tuple[int | None, ...]  # position of that type in the system's type list

    @property
    def fields(self) -> tuple[str, ...]:
        """The compact fields actually written (those whose type exists)."""
        return tuple(f for f, i in zip(FIELDS, self.index, strict=True) if i is not None)


def select_fields(header: ObsHeader, system: str, signal: str,
                  second: dict[str, str | None] | None = None) -> Selection:
    """The types of ``system`` for code, phase, Doppler, strength and band strength, and
    ``second`` (the types of the fields ``P1 P2 C2 L2``, None where absent)."""
    types = header.types_for(system)
    wanted = [f"{kind}{signal}" for kind in "CLDS"]
    band = [t for t in types if t.startswith(f"S{signal[0]}") and t != wanted[3]]
    wanted.append(band[0] if band else None)
    wanted += [(second or {}).get(f) for f in FIELDS[5:]]
    index = tuple(types.index(t) if t in types else None for t in wanted)
    codes = tuple(t if i is not None else None for t, i in zip(wanted, index, strict=True))
    return Selection(system, signal, codes, index)


def compact_records(lines: list[str], header: ObsHeader, body: Body, records: np.ndarray,
                    selection: Selection) -> np.ndarray:
    """``(len(records), 16 * len(selection.fields))`` ASCII matrix: the selected fields."""
    epoch = body.sat_epoch[records]
    rank = records - np.searchsorted(body.sat_epoch, epoch)
    first = (body.first[epoch] + rank * body.nrec).tolist()
    if header.major == 2:
        n_fields = 5 * body.nrec
        text = "".join("".join(f"{ln[:80]:80s}" for ln in lines[f:f + body.nrec])
                       for f in first)
    else:
        n_fields = len(header.types_for(selection.system))
        width = 16 * n_fields
        text = "".join(f"{lines[f][3:3 + width]:{width}s}" for f in first)
    fields = np.frombuffer(text.encode("ascii", "replace"), dtype=np.uint8).reshape(
        len(first), n_fields, 16)
    picks = [i for i in selection.index if i is not None]
    return fields[:, picks].reshape(len(first), 16 * len(picks))


def compact_text(rows: np.ndarray, epoch_of: np.ndarray, slot: np.ndarray,
                 fields: tuple[str, ...]) -> str:
    """RINEX 2.11 text of compact records: epoch ``k`` of the call is at 00:00:00 + k s.

    Parameters
    ----------
    rows : ndarray (n, 16 * len(fields)) uint8
        Compact records, grouped by epoch in increasing ``epoch_of``.
    epoch_of : ndarray (n,) int
        0-based epoch number within the call (0 .. 86399).
    slot : ndarray (n,) int
        Satellite label 1-36 within the call.
    fields : tuple of str
        The observation types of the columns of ``rows`` (a subset of :data:`FIELDS`).
    """
    header = [f"{2.11:9.2f}{'':11s}{'O':20s}{'G':20s}RINEX VERSION / TYPE",
              f"{f'{len(fields):6d}' + ''.join(f'{t:>6s}' for t in fields):60s}"
              "# / TYPES OF OBSERV",  # at most 9 fields: one header line
              f"{2000:6d}{1:6d}{1:6d}{0:6d}{0:6d}{0.0:13.7f}     GPS" + " " * 9
              + "TIME OF FIRST OBS",
              " " * 60 + "END OF HEADER"]
    bounds = np.r_[0, np.flatnonzero(np.diff(epoch_of)) + 1, len(epoch_of)]
    width = rows.shape[1]
    record_lines = rows.tobytes().decode("ascii")
    out = header
    for k in range(len(bounds) - 1):
        lo, hi = bounds[k], bounds[k + 1]
        seconds = int(epoch_of[lo])
        ids = [f"G{s:02d}" for s in slot[lo:hi].tolist()]
        out.append(f" 00  1  1 {seconds // 3600:2d} {seconds // 60 % 60:2d}"
                   f"{seconds % 60:11.7f}  0{len(ids):3d}" + "".join(ids[:12]))
        out += [" " * 32 + "".join(ids[j:j + 12]) for j in range(12, len(ids), 12)]
        out += [record_lines[width * r + c:width * r + min(c + 80, width)]
                for r in range(lo, hi) for c in range(0, width, 80)]
    return "\n".join(out) + "\n"


def slot_groups(sats: np.ndarray) -> list[np.ndarray]:
    """Split the distinct satellites of a call into groups of at most :data:`SLOTS`."""
    distinct = np.unique(sats)
    return [distinct[i:i + SLOTS] for i in range(0, len(distinct), SLOTS)]
