"""How an observation table is built: the documented settings of :mod:`bcead.model`.

:class:`ObservationSettings` (with its sections :class:`ArcSettings` and :class:`SppSettings`)
is what :func:`bcead.model.build.build_table` and :func:`bcead.model.build.complete_smartloc`
take, the ``table:`` section of a dataset spec (:mod:`bcead.datasets`) and what ``bcead
observations`` fills from its flags. Fields use :mod:`bcead.fields`: each has its unit, meaning
and source, and is checked on construction.

Examples
--------
>>> s = ObservationSettings(elevation_mask_deg=15)
>>> s.elevation_mask_deg, s.mask_for("smartloc"), ObservationSettings().mask_for("smartloc")
(15.0, 15.0, 0.0)
>>> ObservationSettings(nominal=(1.0, 2.0, 3.0)).apriori_source()
'nominal'
"""

from __future__ import annotations

from dataclasses import dataclass, field

from bcead.errors import InputError
from bcead.fields import Validated
from bcead.fields import field_ as _f
from bcead.sources import BCE_RNX, DATA_MAKE

__all__ = ["FORMAT_MASK_DEG", "ArcSettings", "ObservationSettings", "SppSettings"]


FORMAT_MASK_DEG = {"rinex": 10.0, "smartloc": 0.0}
"""Elevation mask of each observation format when none is set, deg (RINEX: the authors' 10;
smartLoc files are already screened by their producer)."""


@dataclass(frozen=True)
class ArcSettings(Validated):
    """Carrier-phase arc detection (the authors' GPSTk DiscontinuityCorrector settings)."""

    threshold_sigma: float = _f(5.5, "jump test threshold k (GPSTk's default is 4.5)",
                                source=f"{DATA_MAKE} --break_thresh", low=0.0)
    window: int = _f(1500, "most samples of the running statistics",
                     source=f"{DATA_MAKE} --break_window", low=1)
    max_gap_s: float | None = _f(None, "largest gap inside an arc; None = 1.1 x the observation "
                                 "interval (0.11 s at 10 Hz, the authors' value)", "s",
                                 f"{BCE_RNX}", low=0.0)
    init_sigma_m: float = _f(4.0, "standard deviation of the bias assumed after a reset", "m",
                             low=0.0)
    unstable_period_s: float = _f(0.0, "delete this long after a slip of a satellite already "
                                  "seen (authors: 31 s)", "s", f"{BCE_RNX}", low=0.0)


@dataclass(frozen=True)
class SppSettings(Validated):
    """Single point positioning: weighting, iteration and validation (RTKLIB pntpos defaults)."""

    code_sigma_a_m: float = _f(0.3, "code variance a^2 + b^2 / sin(el): a", "m",
                               "RTKLIB err = 100 x 0.003", low=0.0)
    code_sigma_b_m: float = _f(0.3, "code variance a^2 + b^2 / sin(el): b", "m",
                               "RTKLIB err = 100 x 0.003", low=0.0)
    code_bias_sigma_m: float = _f(0.3, "code-bias model error added to the variance", "m",
                                  "RTKLIB", low=0.0)
    ephemeris_sigma_m: float = _f(2.4, "ephemeris error added to the variance (URA of the 2-m "
                                  "broadcast accuracy class)", "m", "RTKLIB", low=0.0)
    iono_error_factor: float = _f(0.5, "Klobuchar model error: (this x I)^2 added", "-",
                                  "RTKLIB", low=0.0)
    tropo_sigma_m: float = _f(0.3, "Saastamoinen model error: (this / (sin el + 0.1))^2 added",
                              "m", "RTKLIB", low=0.0)
    elevation_mask_deg: float = _f(10.0, "mask once the position is known (table building "
                                   "uses the table's mask instead)", "deg", low=-90.0,
                                   high=90.0)
    max_iterations: int = _f(10, "Gauss-Newton steps per epoch", source="RTKLIB", low=1)
    tolerance_m: float = _f(1e-4, "stop an epoch when its step is below this", "m",
                            "RTKLIB", low=0.0)
    chi2_alpha: float | None = _f(1e-3, "reject a solution by a chi-square test of its weighted "
                                  "residuals at this level; None = no test", "-", "RTKLIB",
                                  low=0.0, high=1.0)
    max_gdop: float = _f(30.0, "reject a solution above this GDOP", "-", "RTKLIB", low=0.0)
    outlier_sigma: float | None = _f(None, "remove the worst residual above this many sigma and "
                                     "re-solve; None = no screening", "-", low=0.0)
    max_outliers: int = _f(3, "most residuals removed per epoch by the screening", low=0)


@dataclass(frozen=True)
class ObservationSettings(Validated):
    """How the observation table is built from an observation file and its ephemerides."""

    elevation_mask_deg: float | None = _f(None, "elevation mask; None = the format's "
                                          "(RINEX 10, smartLoc 0)", "deg",
                                          f"{BCE_RNX} (10 deg)", low=-90.0, high=90.0)
    systems: tuple[str, ...] = _f(("G",), "RINEX: constellation letters kept (broadcast "
                                  "navigation is GPS only)")
    arcs: ArcSettings = field(default_factory=ArcSettings)
    apriori: str | None = _f(None, "RINEX a-priori receiver position: 'spp' per-epoch single "
                             "point positioning, 'header' the APPROX POSITION XYZ, 'nominal' "
                             "the dataset's fixed point; None = 'nominal' when the dataset "
                             "gives the table a nominal point, else 'spp'",
                             choices=("spp", "header", "nominal"))
    iono: str = _f("klobuchar", "RINEX ionosphere: 'klobuchar' (L1 with the broadcast model), "
                   "'iono_free' (the GPS L1 / L2 ionosphere-free combination of code and phase: "
                   "files with a second frequency, P2 / C2 or RINEX 3 C2W / C2L; noise x 2.98; "
                   "bcead.model.combination) or 'none'",
                   source=f"{BCE_RNX}; IS-GPS-200 20.3.3.3.3.3; RTKLIB pntpos",
                   choices=("klobuchar", "iono_free", "none"))
    tropo_mapping: str = _f("secant", "RINEX: Saastamoinen with RTKLIB's secant mapping, with "
                            "Niell's, or no troposphere", choices=("secant", "niell", "none"))
    pseudorange_bounds_m: tuple[float, float] = _f((1.5e7, 3.0e7), "RINEX: plausible code "
                                                   "values", "m", "GPSTk SimpleFilter")
    min_satellites: int = _f(4, "RINEX: epochs with fewer satellites after the mask are "
                             "dropped (authors: more than 3)", source=f"{BCE_RNX}", low=1)
    cn0_from_ssi: bool = _f(False, "RINEX without an S (C/N0) observation of a signal: take "
                            "the signal-strength digit's midpoint 6 SSI + 3 as its C/N0, so that "
                            "noise.weighting 'cn0' and BCE-AD's snr feature use it; false (the "
                            "default) leaves it unknown (NaN): the digit is coarse, often 9 "
                            "(>= 54 dB-Hz) on every record. Counted in the table's attrs "
                            "either way", "-", "RINEX 2.11 / 3.04 signal-strength table")
    spp: SppSettings = field(default_factory=SppSettings)
    odometry: bool = _f(True, "libRSF files (smartLoc, Chemnitz City): keep the recording's "
                        "odom3 odometry with the table, in the same Parquet file "
                        "(bcead.odometry; what motion.model odometry integrates)")
    window_s: tuple[float, float] | None = _f(None, "keep the epochs in [start, end) seconds "
                                              "after the first epoch of the observation file "
                                              "(e.g. [0, 72.05] the first half of the embedded "
                                              "part 1); null = every epoch", "s", low=0.0)
    nominal: tuple[float, float, float] | None = field(default=None)
    """ECEF point (m) of ``apriori='nominal'`` and of ``.gtsam`` files (set from the dataset's
    ``nominal``, or ``bcead observations --nominal``; not a ``table:`` key)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.window_s is not None and not self.window_s[0] < self.window_s[1]:
            raise InputError(None, f"setting 'table.window_s' must be [start, end] with start < "
                                   f"end, got {list(self.window_s)}")

    def mask_for(self, fmt: str) -> float:
        """The elevation mask applied to format ``fmt`` (``rinex``, ``smartloc``...), deg."""
        if self.elevation_mask_deg is not None:
            return self.elevation_mask_deg
        return FORMAT_MASK_DEG.get(fmt, 0.0)

    def apriori_source(self) -> str:
        """The a-priori position used for RINEX: :attr:`apriori`, or its default."""
        return self.apriori or ("nominal" if self.nominal is not None else "spp")
