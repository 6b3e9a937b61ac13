"""From raw observations and ephemerides to the observation table (:mod:`bcead.obs`).

Order of work (RINEX input): select systems and plausible pseudoranges; carrier-phase arcs on
all selected rows (:mod:`bcead.model.arcs`); satellite states at the transmit time implied by
each pseudorange; code biases; the a-priori receiver position of every epoch (single point
positioning by default, recomputing Sagnac, elevation, ionosphere and troposphere at every
iteration); every modelled term about that position; the elevation mask; epochs with too few
satellites dropped; epochs renumbered.

Terms not modelled here are 0 in the table: ``sat_pco`` (broadcast orbits already refer to the
antenna phase centre; with SP3 orbits the centre-of-mass to phase-centre offset, up to about
1.7 m mostly along the line of sight, would need an ANTEX file and is left to the receiver
clock) and ``windup`` (single-frequency code-driven use; no attitude model).
"""

from __future__ import annotations

import dataclasses
import logging

import numpy as np
import pandas as pd

from bcead.constants import C_LIGHT, SECONDS_PER_WEEK
from bcead.errors import InputError
from bcead.io.nav import BroadcastNav
from bcead.model.arcs import assign_arcs
from bcead.model.combination import NOISE_FACTOR, combine, iono_free_code_bias
from bcead.model.ephemeris import Ephemeris, code_bias_m
from bcead.model.geometry import (
    PhysicalTerms,
    Terms,
    elevation_azimuth,
    sagnac_rotate,
    transmit_state,
)
from bcead.model.settings import ObservationSettings, SppSettings
from bcead.model.spp import EARTH_SURFACE_M, solve_epochs
from bcead.obs import conform, validate

log = logging.getLogger(__name__)

__all__ = ["ObservationSettings", "build_table", "complete_smartloc"]

_RAW_REQUIRED = ("week", "tow", "system", "prn", "sat", "pseudorange")
_GPS_EPOCH = np.datetime64("1980-01-06T00:00:00", "s")


def build_table(raw: pd.DataFrame, ephemeris: Ephemeris, *, nav: BroadcastNav | None = None,
                dcb=None, settings: ObservationSettings | None = None) -> pd.DataFrame:
    """Observation table of raw observations (:func:`bcead.io.rinex_obs.read_obs` frame).

    Parameters
    ----------
    raw : DataFrame
        Raw observations; attrs ``source``, ``approx_position``, ``interval`` are used.
    ephemeris : Ephemeris
        Broadcast or precise ephemeris.
    nav : BroadcastNav, optional
        Source of the Klobuchar coefficients (required when ``settings.iono == "klobuchar"``).
    dcb : sequence of DcbTable, optional
        CODE P1-C1 / P1-P2 biases (see :func:`bcead.model.ephemeris.code_bias_m`).
    settings : ObservationSettings, optional

    Returns
    -------
    DataFrame
        Conformed and validated observation table.
    """
    s = settings or ObservationSettings()
    source = raw.attrs.get("source")
    raw, combined = _combination(raw, s, source)
    rows, implausible = _select(raw, s, source)
    t = rows["week"].to_numpy(float) * SECONDS_PER_WEEK + rows["tow"].to_numpy(float)
    arcs = assign_arcs(t, rows["sat"].to_numpy(object), rows["pseudorange"].to_numpy(),
                       rows["phase"].to_numpy(), rows["lli"].to_numpy(),
                       rows["epoch_flag"].to_numpy(), s.arcs, raw.attrs.get("interval"))
    rows = rows.assign(arc=arcs.arc)[arcs.keep]
    t = t[arcs.keep]
    dropped = {"no second-frequency code (iono_free)": combined.get("one_frequency", 0),
               f"pseudorange outside [{s.pseudorange_bounds_m[0]:g}, "
               f"{s.pseudorange_bounds_m[1]:g}] m": implausible,
               "unstable tracking (carrier-phase arc checks)": int((~arcs.keep).sum())}
    sats = rows["sat"].to_numpy(object)
    state, _ = transmit_state(ephemeris, sats, t, rows["pseudorange"].to_numpy())
    if not state.valid.any():
        raise InputError(source, f"no observation is covered by the ephemeris "
                                 f"{ephemeris.source}")
    ok = state.valid
    dropped["satellite not covered by the ephemeris"] = int((~ok).sum())
    rows, t = rows[ok].reset_index(drop=True), t[ok]
    sats = sats[ok]
    if s.iono == "iono_free":
        bias = iono_free_code_bias(sats, rows["c1_used"].to_numpy(), rows["c2_used"].to_numpy(),
                                   dcb)
    else:
        bias = code_bias_m(sats, ephemeris, state.tgd[ok], dcb, code=_code_kind(raw))
    clock_m, rel_m = C_LIGHT * state.clock[ok], -C_LIGHT * state.relativity[ok]
    epoch_t, epoch = np.unique(t, return_inverse=True)
    terms = PhysicalTerms(state.pos[ok], rows["tow"].to_numpy(float), _day_of_year(t),
                          *_klobuchar_coefficients(s, nav, source), s.tropo_mapping,
                          iono_error_factor=s.spp.iono_error_factor,
                          tropo_sigma_m=s.spp.tropo_sigma_m)
    corrected = rows["pseudorange"].to_numpy() + clock_m - rel_m - bias
    rx_epoch = _apriori(s, raw, epoch, rows["system"].to_numpy(object), corrected, terms,
                        len(epoch_t), source, NOISE_FACTOR if combined else 1.0)
    rx = rx_epoch[epoch]
    final = terms.at(rx, np.ones(len(rx), bool))
    frame = rows.assign(
        sat_x=final["sat"][:, 0], sat_y=final["sat"][:, 1], sat_z=final["sat"][:, 2],
        sat_clock=clock_m, relativity=rel_m, code_bias=bias, iono=final["iono"],
        tropo=final["tropo"], shapiro=final["shapiro"], sat_pco=0.0, windup=0.0,
        elevation=final["el"], azimuth=final["az"], rx_x=rx[:, 0], rx_y=rx[:, 1],
        rx_z=rx[:, 2], epoch=epoch, pr_variance=np.nan)
    frame = _finish(frame, s)
    if frame.empty:
        raise InputError(source, f"no epoch keeps {s.min_satellites} satellites above the "
                                 f"{s.mask_for('rinex')} deg mask")
    frame, cn0 = _cn0_from_ssi(frame, s, source)
    table = conform(frame, source)
    table.attrs = {"source": str(source), "format": "rinex", "time_system": "GPS",
                   "elevation_mask_deg": s.mask_for("rinex"), "ephemeris": ephemeris.source,
                   "apriori": s.apriori_source(), "iono_model": s.iono,
                   "tropo_model": f"saastamoinen/{s.tropo_mapping}", "cn0_from_ssi": cn0}
    if combined:
        table.attrs.update(code_noise_factor=NOISE_FACTOR, phase_noise_factor=NOISE_FACTOR,
                           combination={k: v for k, v in combined.items()
                                        if k != "one_frequency"})
    if s.apriori_source() == "nominal":
        table.attrs["nominal"] = list(s.nominal)
    validate(table, source)
    _warn_dropped(source, raw, dropped, len(epoch_t), table, s)
    return table


def _warn_dropped(source, raw: pd.DataFrame, dropped: dict[str, int], n_epochs: int,
                  table: pd.DataFrame, s: ObservationSettings) -> None:
    """One warning with the counts and reasons of records dropped as unusable (not for the
    elevation mask or the choice of systems, which are settings)."""
    reasons = {why: n for why, n in dropped.items() if n}
    if not reasons:
        return
    lost = n_epochs - table["epoch"].nunique()
    log.warning("%s: dropped %d of %d records: %s; %d of %d epochs then kept fewer than %d "
                "satellites above the %g deg mask and were dropped", source,
                sum(reasons.values()), len(raw),
                ", ".join(f"{n} {why}" for why, n in reasons.items()), lost, n_epochs,
                s.min_satellites, s.mask_for("rinex"))


def _cn0_from_ssi(frame: pd.DataFrame, s: ObservationSettings, source
                  ) -> tuple[pd.DataFrame, dict]:
    """C/N0 that is a RINEX signal-strength digit (``snr_from_ssi``): kept only with
    ``s.cn0_from_ssi``; said in one warning, counted in the table's attrs."""
    from_ssi = frame["snr_from_ssi"].to_numpy(bool)
    count = {"rows": int(from_ssi.sum()), "of": len(frame), "kept": bool(s.cn0_from_ssi)}
    if not count["rows"]:
        return frame, count
    what = ("kept as their C/N0 (table.cn0_from_ssi), for the C/N0 weighting and BCE-AD's snr "
            "feature" if s.cn0_from_ssi else "left unknown (NaN): no C/N0 weighting or BCE-AD "
            "snr feature uses them (table.cn0_from_ssi: true keeps them)")
    log.warning("%s: %d of %d measurements have no S (C/N0) observation, only the "
                "signal-strength digit (6 SSI + 3 dB-Hz); %s", source, count["rows"], len(frame),
                what)
    if not s.cn0_from_ssi:
        frame = frame.assign(snr=np.where(from_ssi, np.nan, frame["snr"].to_numpy(float)))
    return frame, count


def _select(raw: pd.DataFrame, s: ObservationSettings, source) -> tuple[pd.DataFrame, int]:
    missing = [c for c in _RAW_REQUIRED if c not in raw.columns]
    if missing:
        raise InputError(source, f"raw observations lack the columns {missing}")
    rows = raw.copy()
    for name, default in (("phase", np.nan), ("doppler", np.nan), ("snr", np.nan), ("lli", 0),
                          ("epoch_flag", 0), ("wavelength", np.nan), ("snr_from_ssi", False)):
        if name not in rows.columns:
            rows[name] = default
    low, high = s.pseudorange_bounds_m
    pr = rows["pseudorange"].to_numpy(float)
    chosen = rows["system"].isin(s.systems).to_numpy() & np.isfinite(pr)
    keep = chosen & (pr >= low) & (pr <= high)
    if not keep.any():
        raise InputError(source, f"no pseudorange of systems {list(s.systems)} within "
                                 f"[{low:.0f}, {high:.0f}] m")
    return rows[keep].reset_index(drop=True), int((chosen & ~keep).sum())


def _combination(raw: pd.DataFrame, s: ObservationSettings, source
                 ) -> tuple[pd.DataFrame, dict[str, int]]:
    """``raw`` as it is, or its GPS ionosphere-free combination (:mod:`bcead.model.combination`)
    and the counts of the codes it used."""
    if s.iono != "iono_free":
        return raw, {}
    if set(s.systems) != {"G"}:
        raise InputError(source, f"iono 'iono_free' combines GPS L1 and L2 only; set systems "
                                 f"to G (got {''.join(s.systems)})")
    combined, counts = combine(raw, source)
    log.info("%s: ionosphere-free combination of %s", source, counts)
    return combined, counts


def _code_kind(raw: pd.DataFrame) -> str:
    """'C' for C/A code, 'P' for P(Y)/W code, from the reader's GPS signal (``1``, ``1C``...)."""
    signals = raw.attrs.get("signals") or {}
    signal = signals.get("G", "1C") if isinstance(signals, dict) else "1C"
    return "P" if signal in ("1P", "1W", "1Y") else "C"


def _klobuchar_coefficients(s: ObservationSettings, nav: BroadcastNav | None, source):
    if s.iono in ("none", "iono_free"):
        return None, None
    if nav is None or nav.ion_alpha is None:
        where = nav.source if nav is not None else source
        raise InputError(where, "the Klobuchar model needs ION ALPHA/BETA (or IONOSPHERIC CORR "
                                "GPSA/GPSB) in a navigation file header; give --nav or use "
                                "iono='none'")
    return nav.ion_alpha, nav.ion_beta


def _day_of_year(t: np.ndarray) -> np.ndarray:
    when = _GPS_EPOCH + np.floor(t).astype("int64").astype("timedelta64[s]")
    year_start = when.astype("datetime64[Y]").astype("datetime64[D]")
    return (when.astype("datetime64[D]") - year_start).astype(float) + 1.0


def _apriori(s, raw, epoch, systems, corrected, terms, n_epochs, source,
             noise_factor: float = 1.0) -> np.ndarray:
    header = raw.attrs.get("approx_position")
    header = None if header is None else np.asarray(header, dtype=float)
    header_ok = header is not None and EARTH_SURFACE_M[0] < np.linalg.norm(header) < 7e6
    apriori = s.apriori_source()
    if apriori == "nominal":
        if s.nominal is None:
            raise InputError(None, "apriori='nominal' needs a nominal ECEF point (x, y, z)")
        return np.tile(np.asarray(s.nominal, dtype=float), (n_epochs, 1))
    if apriori == "header":
        if not header_ok:
            raise InputError(source, "no usable APPROX POSITION XYZ in the header; use the "
                                     "SPP or a nominal a-priori position")
        return np.tile(header, (n_epochs, 1))
    return _spp_apriori(s, epoch, systems, corrected, terms, n_epochs, header if header_ok
                        else None, source, noise_factor)


def _spp_apriori(s, epoch, systems, corrected, terms, n_epochs, header, source,
                 noise_factor: float) -> np.ndarray:
    codes = pd.Categorical(systems, categories=sorted(set(systems), key=lambda c: (c != "G", c)))
    system = codes.codes.astype(np.int64)
    spp = dataclasses.replace(s.spp, elevation_mask_deg=s.mask_for("rinex"))
    x0 = np.zeros((n_epochs, 3)) if header is None else np.tile(header, (n_epochs, 1))
    result = solve_epochs(epoch, system, corrected, terms, x0, settings=spp,
                          noise_factor=noise_factor)
    good = result.converged
    if good.any() and not good.all():   # restart the failures from the nearest solution
        nearest = _nearest(good)
        retry = solve_epochs(epoch, system, corrected, terms, result.position[nearest],
                             settings=spp, noise_factor=noise_factor)
        replace = ~good & retry.converged
        result.position[replace] = retry.position[replace]
        good = good | replace
    if not good.any():
        raise InputError(source, "single point positioning failed at every epoch")
    log.info("a-priori SPP: %d of %d epochs solved, %d valid", good.sum(), n_epochs,
             result.valid.sum())
    return result.position[_nearest(good)]


def _nearest(good: np.ndarray) -> np.ndarray:
    """Index of the nearest ``good`` epoch (itself where good)."""
    idx = np.flatnonzero(good)
    pos = np.searchsorted(idx, np.arange(len(good)))
    left = idx[np.clip(pos - 1, 0, len(idx) - 1)]
    right = idx[np.clip(pos, 0, len(idx) - 1)]
    here = np.arange(len(good))
    return np.where(np.abs(here - left) <= np.abs(right - here), left, right)


def _finish(frame: pd.DataFrame, s: ObservationSettings) -> pd.DataFrame:
    frame = frame[frame["elevation"].to_numpy() >= s.mask_for("rinex")]
    counts = frame.groupby("epoch")["sat"].transform("size")
    frame = frame[counts.to_numpy() >= s.min_satellites]
    frame = frame.assign(epoch=pd.factorize(frame["epoch"], sort=True)[0])
    return frame.reset_index(drop=True)


class _SagnacOnly:
    """Terms for pseudoranges already corrected: Sagnac rotation only, the file's elevations."""

    def __init__(self, pos_tx: np.ndarray, elevation: np.ndarray):
        self.pos_tx, self.elevation = pos_tx, elevation

    def __call__(self, rx_rows: np.ndarray, known: np.ndarray) -> Terms:
        rng = np.linalg.norm(self.pos_tx - rx_rows, axis=1)
        for _ in range(2):
            sat = sagnac_rotate(self.pos_tx, rng / C_LIGHT)
            rng = np.linalg.norm(sat - rx_rows, axis=1)
        zeros = np.zeros(len(rng))
        return Terms(sat, self.elevation, zeros, zeros)


def complete_smartloc(raw: pd.DataFrame, *, elevation_mask_deg: float = 0.0,
                      spp: SppSettings | None = None) -> pd.DataFrame:
    """Observation table of smartLoc pseudoranges (:func:`bcead.io.smartloc.read_smartloc`).

    The file's pseudoranges are already corrected (satellite clock, atmosphere), so every
    correction column is 0 and ``pr_variance`` is the file's variance. Its satellite positions
    are at transmit time in the transmit-time frame (libRSF applies the Earth rotation in its
    ``Pseudorange3_ECEF`` factor); here they are rotated into the receive-time frame about the
    a-priori position: single point positioning with the file's variances, one clock offset per
    further system. ``tow`` is the file's relative time, ``week`` 0; the elevation is the file's,
    the azimuth is computed. Epochs are kept whatever their satellite count.

    Parameters
    ----------
    raw : DataFrame
        :func:`~bcead.io.smartloc.read_smartloc` frame: ``week`` (0), ``tow`` (relative s),
        ``system``, ``prn``, ``sat``, ``pseudorange``, ``pr_variance``, ``sat_x/y/z``,
        ``elevation``, ``snr``.
    elevation_mask_deg : float, default=0.0
        Applied with the file's elevations.
    spp : SppSettings, optional
    """
    source = raw.attrs.get("source")
    need = ("tow", "system", "prn", "sat", "pseudorange", "pr_variance", "sat_x", "sat_y",
            "sat_z", "elevation")
    missing = [c for c in need if c not in raw.columns]
    if missing:
        raise InputError(source, f"smartLoc frame lacks the columns {missing}")
    rows = raw[raw["elevation"].to_numpy() >= elevation_mask_deg]
    epoch_t, epoch = np.unique(rows["tow"].to_numpy(float), return_inverse=True)
    rows = rows.assign(epoch=epoch).sort_values(["epoch", "system", "prn"], kind="stable")
    dup = rows.duplicated(["epoch", "sat"])
    if dup.any():
        log.warning("%s: %d duplicate satellite rows in an epoch dropped", source, dup.sum())
        rows = rows[~dup]
    if rows.empty:
        raise InputError(source, f"no pseudorange above {elevation_mask_deg} deg elevation")
    epoch = rows["epoch"].to_numpy()
    codes = sorted(rows["system"].unique(), key=lambda c: (c != "G", c))
    system = pd.Categorical(rows["system"], categories=codes).codes.astype(np.int64)
    pos_tx = rows[["sat_x", "sat_y", "sat_z"]].to_numpy(float)
    model = _SagnacOnly(pos_tx, rows["elevation"].to_numpy(float))
    settings = dataclasses.replace(spp or SppSettings(), elevation_mask_deg=elevation_mask_deg)
    result = solve_epochs(epoch, system, rows["pseudorange"].to_numpy(float), model,
                          np.zeros((len(epoch_t), 3)),
                          source_variance=rows["pr_variance"].to_numpy(float), settings=settings)
    if not result.converged.any():
        raise InputError(source, "single point positioning failed at every epoch")
    rx = result.position[_nearest(result.converged)][epoch]
    sat = model(rx, np.ones(len(rx), bool)).sat_pos
    _, azimuth = elevation_azimuth(rx, sat)
    frame = rows.assign(week=0, sat_x=sat[:, 0], sat_y=sat[:, 1], sat_z=sat[:, 2],
                        azimuth=azimuth, rx_x=rx[:, 0], rx_y=rx[:, 1], rx_z=rx[:, 2])
    if "snr" not in frame.columns:
        frame["snr"] = np.nan
    table = conform(frame, source)
    table.attrs = {"source": str(source), "format": "smartloc", "time_system": "relative",
                   "elevation_mask_deg": elevation_mask_deg, "apriori": "spp"}
    validate(table, source)
    return table
