"""Specular reflection off building facades: geometry, Fresnel loss, polarisation, roughness.

A non-line-of-sight (NLOS) signal reaches the antenna by reflection off the facade across the
road from the building that blocks the direct ray. The facades along each side of the road are a
sequence of segments (a Poisson process over the distance travelled, mean length 30 m), each
with its own distance from the antenna, material and surface roughness, so the same place always
reflects the same way and the reflection changes abruptly from one building to the next.

Geometry (image method, infinite vertical plane)
    A facade parallel to the road at a perpendicular distance ``w`` from the antenna adds the
    excess path ``2 w cos(e) |sin(beta)|`` to a ray from elevation ``e`` and azimuth ``beta``
    relative to the road, and the ray meets the wall at the grazing angle ``gamma`` with
    ``sin(gamma) = cos(e) |sin(beta)|``. ``w`` is log-normal, median 12 m, sigma_ln 0.5,
    within 4-60 m (suburban street half-width plus set-back; beyond about 60 m a facade of a
    suburban building, 10-15 m high, no longer covers the mirrored ray above the 10-deg mask).
Fresnel reflection (ITU-R P.2040-1, sec. 2.2.1 and Table 3)
    Complex relative permittivity ``eta = a f^b - j 17.98 c f^d / f`` (f in GHz) of concrete,
    brick, glass, wood and metal (conductivity 1e7 S/m), and the coefficients
    ``Gamma_TE = (sin g - sqrt(eta - cos^2 g)) / (sin g + sqrt(eta - cos^2 g))`` and
    ``Gamma_TM = (eta sin g - sqrt(eta - cos^2 g)) / (eta sin g + sqrt(eta - cos^2 g))``. A
    right-hand circularly polarised wave keeps its hand with ``(Gamma_TM + Gamma_TE) / 2`` and
    is reversed with ``(Gamma_TM - Gamma_TE) / 2``: near-grazing reflections stay RHCP, steeper
    ones (beyond the Brewster angle) come back mostly LHCP (as in GNSS reflectometry, e.g.
    Zavorotny & Voronovich 2000, *IEEE TGRS* 38(2)). Material mix, a documented choice for
    suburban West Virginia: concrete 35 %, brick 25 %, glass 15 %, wood 15 %, metal 10 %.
Antenna polarisation
    The RHCP patch receives the LHCP part through its cross-polarisation discrimination
    ``XPD = 20 log10((r + 1) / (r - 1))``, ``r`` the axial ratio (linear) toward the ray; the
    axial ratio of a low-cost vehicle patch is taken as ``1.5 + 6.5 cos^2(e)`` dB (1.5 dB at
    zenith, about 8 dB at the horizon: XPD 21 dB at zenith, 9 dB at 30 deg elevation).
Roughness (Rayleigh criterion; Beckmann & Spizzichino 1963)
    The specular power is scaled by ``exp(-8 (pi sigma_h sin(gamma) / lambda)^2)``, ``sigma_h``
    U(0.5, 3) cm per facade (masonry, siding) and 0.2 cm for glass.

The resulting NLOS reflection loss is mostly 8-25 dB (median about 13 dB): a cross-polarised
reflection off masonry loses the ~8 dB of the Fresnel coefficient plus the antenna's XPD; a
near-grazing one keeps its hand and loses only a few dB.

Ground reflection (open surroundings)
    Where no facade or tree line is near, the only reflector is the ground: the image of the
    satellite below the horizon, excess path ``2 h sin(e)`` for the antenna height ``h = 1.8 m``
    (a car roof), Fresnel coefficients of medium dry ground (ITU-R P.2040-1 Table 3) with the
    same polarisation and roughness (2 cm) factors, received through the antenna's pattern
    below its horizon: the gain at the horizon falling by 20 dB toward nadir (the roof is the
    patch's ground plane). This gives a Rician factor of about 10 dB at 10 deg and above 25 dB
    from 30 deg up, with excess delays under 3.6 m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bcead.constants import GPS_L1_HZ, GPS_L1_WAVELENGTH
from bcead.replay.processes import stream

MATERIALS = ("concrete", "brick", "glass", "wood", "metal")
"""Facade materials (ITU-R P.2040-1 Table 3)."""
_P2040 = {  # a, b, c, d: eta' = a f^b, sigma = c f^d S/m (f in GHz)
    "concrete": (5.24, 0.0, 0.0462, 0.7822),
    "brick": (3.91, 0.0, 0.0238, 0.16),
    "glass": (6.31, 0.0, 0.0036, 1.3394),
    "wood": (1.99, 0.0, 0.0047, 1.0718),
    "metal": (1.0, 0.0, 1e7, 0.0),
    "medium dry ground": (15.0, -0.1, 0.035, 1.63),
}


def permittivity(material: str, freq_hz: float = GPS_L1_HZ) -> complex:
    """Complex relative permittivity ``eta' - j eta''`` of a material (ITU-R P.2040-1)."""
    a, b, c, d = _P2040[material]
    f = freq_hz / 1e9
    return complex(a * f**b, -17.98 * c * f**d / f)


def circular_reflection(eta: np.ndarray, sin_grazing: np.ndarray) -> tuple[np.ndarray, ...]:
    """Co- and cross-polarised (RHCP -> RHCP, RHCP -> LHCP) Fresnel amplitude coefficients.

    Parameters
    ----------
    eta : numpy.ndarray of complex
        Relative permittivity of the reflector.
    sin_grazing : numpy.ndarray
        Sine of the grazing angle between the ray and the surface.

    Examples
    --------
    >>> co, cross = circular_reflection(np.array([5.0 + 0j]), np.array([1.0]))
    >>> round(float(abs(co[0])), 6), round(float(abs(cross[0])), 4)  # normal: all cross-polar
    (0.0, 0.382)
    """
    s = np.asarray(sin_grazing, dtype=float)
    root = np.sqrt(np.asarray(eta, dtype=complex) - (1.0 - s * s))
    te = (s - root) / (s + root)
    tm = (eta * s - root) / (eta * s + root)
    return (tm + te) / 2.0, (tm - te) / 2.0


def cross_polar_discrimination_db(elevation_deg: np.ndarray, zenith_ar_db: float = 1.5,
                                  horizon_ar_db: float = 8.0) -> np.ndarray:
    """XPD of the RHCP patch toward an elevation, dB, from its axial ratio (see module doc)."""
    cos_e = np.cos(np.radians(elevation_deg))
    ar = 10.0 ** ((zenith_ar_db + (horizon_ar_db - zenith_ar_db) * cos_e**2) / 20.0)
    return 20.0 * np.log10((ar + 1.0) / (ar - 1.0))


def roughness_factor(sigma_h_m: np.ndarray, sin_grazing: np.ndarray) -> np.ndarray:
    """Specular power factor of a rough surface, ``exp(-8 (pi sigma_h sin g / lambda)^2)``."""
    x = np.pi * np.asarray(sigma_h_m) * np.asarray(sin_grazing) / GPS_L1_WAVELENGTH
    return np.exp(-8.0 * x * x)


@dataclass(frozen=True)
class FacadeModel:
    """Facade segments along each side of the road (see module doc)."""

    segment_mean_m: float = 30.0
    distance_median_m: float = 12.0
    distance_sigma_ln: float = 0.5
    distance_range_m: tuple[float, float] = (4.0, 60.0)
    material_probabilities: tuple[float, ...] = (0.35, 0.25, 0.15, 0.15, 0.10)
    roughness_range_m: tuple[float, float] = (0.005, 0.03)
    glass_roughness_m: float = 0.002
    zenith_axial_ratio_db: float = 1.5
    horizon_axial_ratio_db: float = 8.0


class Facades:
    """The facade segments of one side of the road.

    Parameters
    ----------
    seed : int
        The replay's seed.
    side : int
        0 left, 1 right (its own random stream).
    length_m : float
        Length of the route, m.
    model : FacadeModel
    """

    def __init__(self, seed: int, side: int, length_m: float, model: FacadeModel = FacadeModel()):
        rng = stream(seed, "env-facades", side)
        self.model = model
        n = int(length_m / model.segment_mean_m * 2.0) + 16
        ends = np.cumsum(rng.exponential(model.segment_mean_m, n))
        while ends[-1] < length_m:
            ends = np.r_[ends, ends[-1] + np.cumsum(rng.exponential(model.segment_mean_m, n))]
        self.ends = ends
        k = len(ends)
        self.distance = np.clip(model.distance_median_m * np.exp(
            model.distance_sigma_ln * rng.standard_normal(k)), *model.distance_range_m)
        self.material = rng.choice(len(MATERIALS), size=k, p=model.material_probabilities)
        lo, hi = model.roughness_range_m
        self.roughness = np.where(np.array(MATERIALS)[self.material] == "glass",
                                  model.glass_roughness_m, rng.uniform(lo, hi, k))
        self.eta = np.array([permittivity(m) for m in MATERIALS])[self.material]

    def segment(self, s: np.ndarray) -> np.ndarray:
        """Index of the facade segment at travelled distances ``s`` (m)."""
        return np.minimum(np.searchsorted(self.ends, s, side="right"), len(self.ends) - 1)

    def reflect(self, seg: np.ndarray, elevation_deg: np.ndarray, across: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
        """Excess path (m) and reflection loss (dB, positive) of rays off the given segments.

        ``across`` is ``|sin(beta)|``, beta the ray's azimuth relative to the road.
        """
        m = self.model
        cos_e = np.cos(np.radians(elevation_deg))
        sin_g = np.clip(cos_e * across, 1e-3, 1.0)
        excess = 2.0 * self.distance[seg] * sin_g
        co, cross = circular_reflection(self.eta[seg], sin_g)
        xpd = cross_polar_discrimination_db(elevation_deg, m.zenith_axial_ratio_db,
                                            m.horizon_axial_ratio_db)
        power = (np.abs(co) ** 2 + np.abs(cross) ** 2 * 10.0 ** (-xpd / 10.0)) \
            * roughness_factor(self.roughness[seg], sin_g)
        return excess, -10.0 * np.log10(np.maximum(power, 1e-6))


@dataclass(frozen=True)
class GroundModel:
    """The ground reflection of open surroundings (see module doc)."""

    antenna_height_m: float = 1.8
    material: str = "medium dry ground"
    roughness_m: float = 0.02
    back_lobe_db: float = 20.0
    """Gain drop of the antenna from its horizon to nadir, dB."""


def ground_reflection(elevation_deg: np.ndarray, horizon_gain_db: float,
                      gain_db: np.ndarray, ground: GroundModel = GroundModel(),
                      facades: FacadeModel = FacadeModel()) -> tuple[np.ndarray, np.ndarray]:
    """Relative amplitude and excess path (m) of the ground reflection of a direct ray.

    Parameters
    ----------
    elevation_deg : numpy.ndarray
        Elevation of the direct ray, deg (the reflection arrives from its negative).
    horizon_gain_db : float
        Antenna gain at the horizon, dBic.
    gain_db : numpy.ndarray
        Antenna gain toward the direct ray, dBic.
    ground, facades : GroundModel, FacadeModel
        The ground, and the antenna's axial ratios (in the facade model).
    """
    el = np.asarray(elevation_deg, dtype=float)
    sin_e = np.sin(np.radians(np.clip(el, 0.1, 90.0)))
    co, cross = circular_reflection(np.full(el.shape, permittivity(ground.material)), sin_e)
    xpd = cross_polar_discrimination_db(el, facades.zenith_axial_ratio_db,
                                        facades.horizon_axial_ratio_db)
    power = (np.abs(co) ** 2 + np.abs(cross) ** 2 * 10.0 ** (-xpd / 10.0)) \
        * roughness_factor(ground.roughness_m, sin_e)
    below = horizon_gain_db - ground.back_lobe_db * sin_e
    alpha = np.sqrt(power) * 10.0 ** ((below - np.asarray(gain_db)) / 20.0)
    return alpha, 2.0 * ground.antenna_height_m * sin_e
