"""The route's environment: obstructions, foliage, reflections, as fields over travelled distance.

The same place gives the same sky: every environment quantity is a field over the distance ``s``
travelled along the route (1-m grid, exponentially correlated, :func:`gauss_markov`), so a parked
vehicle sees a frozen environment and a moving one sweeps through it. The fields are independent
of the receiver variant: ``lq`` and ``hq`` replay the same IQ record, as in the paper.

Obstructions (common to all satellites; left and right of the road separately)
    Building and tree-line heights are expressed as the elevation ``E`` they mask perpendicular to
    the road. A street canyon of facade elevation ``E`` masks, toward a satellite at azimuth
    ``beta`` relative to the heading, the elevations below ``atan(tan(E) |sin beta|)``: open
    along the street, closed across it. ``E = E_max * clip((z - z0) / (2.5 - z0), 0, 1)`` with
    ``z`` a unit Gauss-Markov field, the clipped ratio raised to the power 0.5. Buildings:
    correlation 50 m, present on 35 % of the road (``z0 = 0.385``), ``E_max = 60 deg``. Trees:
    30 m, 50 % (``z0 = 0``), ``E_max = 50 deg``. With these, 80-86 % of the satellite rows of
    the moving time are LOS, within the LOS-state probabilities of suburban / tree-shaded
    land-mobile-satellite measurements (ITU-R P.681; Lehner & Steingass 2005).
    The route itself tells where reception was hard: where the RTK reference has an outage of at
    least 1 s, both fields are raised by 1.5 (decaying over 40 m of route either side). Within
    30 m of the nominal point (the surveyed "greenhouse" station where every drive starts and
    ends) the masks are scaled down to zero (full strength from 60 m on).
Per satellite (ray-dependent fields, keyed by PRN)
    - LOS through trees: foliage attenuation, log-normal, median 5 dB, sigma_ln 0.5, 6 m
      correlation (leafless December trees; ITU-R P.833-9 and Goldhirsh & Vogel 1998, *Handbook
      of Propagation Effects for Vehicular and Personal Mobile Satellite Systems*: 10-15 dB in
      full foliage at L-band, about a third less without leaves).
    - Diffraction at a building edge: 6 dB at grazing incidence (knife edge), falling linearly to
      0 dB 3 deg above the mask.
    - Short obstacles (poles, trunks, signs, overpasses): 2-m correlated field, 10 dB fades where
      it exceeds 2 sigma (2.3 % of the route).
    - LOS multipath where buildings or trees line the road (a mask on either side): one
      reflection with Rician factor ``K = 3 + 0.25 el`` dB (5.5 dB at 10 deg, 18 dB at 60 deg),
      5 dB less toward an obstructed side, sigma 3 dB, 15 m correlation (land-mobile-satellite
      LOS states measured along suburban and tree-shaded roads, Lehner & Steingass 2005, *ESA
      DLR LMS channel model*; ITU-R P.681); excess delay log-normal, median 8 m, sigma_ln 1.0,
      15 m correlation. In open surroundings (no mask on either side, e.g. at the nominal
      station) the only reflector is the ground (:func:`bcead.replay.reflection.
      ground_reflection`: K about 10 dB at 10 deg, above 25 dB from 30 deg, delays under 4 m).
    - NLOS (direct ray behind a building): the signal is reflected by the facade across the
      road when that facade is high enough to cover the mirrored ray (its mask toward the
      satellite's azimuth exceeds the satellite's elevation: the image method's condition) and
      offers a usable specular surface (probability 0.75: a field with 20 m correlation; not
      at gaps, balconies, irregular fronts); otherwise the satellite is blocked. Reflection
      (:mod:`bcead.replay.reflection`): excess path
      ``2 w cos(e) |sin(beta)|`` from the facade's distance ``w``, loss from its Fresnel
      coefficients, the antenna's cross-polarisation discrimination and the facade's roughness
      (9-22 dB), plus N(0, 2 dB) for what the ideal plane leaves out (finite facades, windows,
      edges; 20 m correlation). The reflector id changes from one facade segment to the next.
    - The obstruction in front of the direct ray (foliage, diffraction, a short obstacle) does
      not attenuate the reflections, which arrive from other directions: the relative amplitude
      of the LOS reflection grows by the direct ray's attenuation, ``alpha = 10^((A - K)/20)``
      (capped at 0.9), as the Rician factor of shadowed land-mobile-satellite states falls with
      the direct power (Lehner & Steingass 2005).
    - Relative phase of the reflection ``theta = theta0 + 2 pi (int kappa ds / lambda + f_s t)``:
      ``kappa`` is the differential-Doppler coefficient of the reflection, ``(u_direct -
      u_reflected) . v / |v|``. By the image method a specular reflection off a surface
      parallel to the motion (the road surface, a facade or tree line along the street) has
      the same along-track direction as the direct ray, so ``kappa`` ~ 0 and its fading is as
      slow as a parked receiver's; scatterers at other orientations (cross streets, parked
      cars, poles, branches) give up to ~1.6. ``kappa`` is therefore a field along the route
      per satellite (15 m correlation, uniform through the normal CDF), not one constant per
      satellite: on (0, 1.6) where facades line the road (a building mask on either side:
      smooth planar reflectors), on (0.2, 1.6) elsewhere (tree lines and street furniture
      scatter diffusely). ``f_s`` ~ U(1, 5) mHz (satellite motion alone: the fading of a
      parked receiver has periods of minutes). The fading frequency is ``kappa v / lambda +
      f_s``: the DLL averages fast fading out, but not the slow one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.special import ndtr

from bcead.constants import GPS_L1_WAVELENGTH
from bcead.replay.processes import gauss_markov, sample_grid, stream
from bcead.replay.reflection import FacadeModel, Facades, GroundModel, ground_reflection
from bcead.replay.signal import LinkBudget, antenna_gain_dbic

LOS, SHADOWED, NLOS, BLOCKED = 0, 1, 2, 3
STATE_NAMES = ("los", "shadowed", "nlos", "blocked")


@dataclass(frozen=True)
class EnvironmentModel:
    """Parameters of the route environment (see module doc for the sources)."""

    step_m: float = 1.0
    building_corr_m: float = 50.0
    building_z0: float = 0.385
    building_max_deg: float = 60.0
    tree_corr_m: float = 30.0
    tree_z0: float = 0.0
    tree_max_deg: float = 50.0
    mask_shape: float = 0.5
    outage_min_s: float = 1.0
    outage_boost: float = 1.5
    outage_length_m: float = 40.0
    open_radius_m: float = 30.0
    open_taper_m: float = 30.0
    foliage_median_db: float = 5.0
    foliage_sigma_ln: float = 0.5
    foliage_corr_m: float = 6.0
    diffraction_db: float = 6.0
    diffraction_zone_deg: float = 3.0
    obstacle_corr_m: float = 2.0
    obstacle_threshold: float = 2.0
    obstacle_db: float = 10.0
    k_base_db: float = 3.0
    k_per_deg: float = 0.25
    k_obstructed_db: float = 5.0
    k_sigma_db: float = 3.0
    k_corr_m: float = 15.0
    los_delay_median_m: float = 8.0
    los_delay_sigma_ln: float = 1.0
    nlos_available: float = 0.75
    nlos_corr_m: float = 20.0
    nlos_scatter_db: float = 2.0
    nlos_diffuse_alpha: float = 0.4
    alpha_max: float = 0.9
    facades: FacadeModel = field(default_factory=FacadeModel)
    ground: GroundModel = field(default_factory=GroundModel)
    kappa_range: tuple[float, float] = (0.2, 1.6)
    kappa_facade_min: float = 0.0
    kappa_corr_m: float = 15.0
    static_fading_hz: tuple[float, float] = (1e-3, 5e-3)


@dataclass
class EnvironmentSample:
    """Environment seen by each measurement row."""

    state: np.ndarray
    """LOS, SHADOWED, NLOS or BLOCKED (int8)."""
    attenuation_db: np.ndarray
    alpha: np.ndarray
    """Relative amplitude of the (LOS) reflection; the diffuse level for NLOS rows."""
    tau_m: np.ndarray
    """Excess delay of the LOS reflection, m."""
    nlos_delay_m: np.ndarray
    """Excess path of the tracked reflection of NLOS rows (0 elsewhere), m."""
    reflector: np.ndarray
    """Id of the reflecting facade segment of NLOS rows (-1 elsewhere)."""
    theta: np.ndarray
    fading_hz: np.ndarray


class RouteEnvironment:
    """Environment fields along one route; :meth:`sample` reads them for measurement rows.

    Parameters
    ----------
    seed : int
        The replay's seed (the fields use their own named streams).
    length_m : float
        Travelled distance of the route, m.
    n_sat : int
        Number of satellite columns (PRN 1..n_sat).
    outages : numpy.ndarray
        ``(k, 2)`` array of (distance m, duration s) of the reference's outages.
    nominal_distance : callable
        Horizontal distance to the nominal point, m, as a function of the distance travelled.
    model : EnvironmentModel
        Parameters.
    budget : LinkBudget
        The antenna gain pattern (for the ground reflection).
    """

    def __init__(self, seed: int, length_m: float, n_sat: int, outages: np.ndarray,
                 nominal_distance, model: EnvironmentModel = EnvironmentModel(),
                 budget: LinkBudget | None = None):
        self.model = m = model
        self.budget = budget if budget is not None else LinkBudget()
        n = int(np.ceil(length_m / m.step_m)) + 2
        s = np.arange(n) * m.step_m
        boost = self._outage_boost(s, outages)
        open_scale = np.clip((nominal_distance(s) - m.open_radius_m) / m.open_taper_m, 0.0, 1.0)
        self.building = {side: m.building_max_deg * open_scale * self._mask(
            gauss_markov(stream(seed, "env-building", k), n, m.step_m, m.building_corr_m) + boost,
            m.building_z0) for k, side in enumerate(("left", "right"))}
        self.trees = {side: m.tree_max_deg * open_scale * self._mask(
            gauss_markov(stream(seed, "env-trees", k), n, m.step_m, m.tree_corr_m) + boost,
            m.tree_z0) for k, side in enumerate(("left", "right"))}
        per_sat = {
            "foliage": m.foliage_corr_m, "obstacle": m.obstacle_corr_m, "k": m.k_corr_m,
            "los_delay": m.k_corr_m, "nlos_avail": m.nlos_corr_m, "nlos_loss": m.nlos_corr_m}
        self.fields = {name: np.column_stack([
            gauss_markov(stream(seed, f"env-{name}", prn), n, m.step_m, corr)
            for prn in range(1, n_sat + 1)]) for name, corr in per_sat.items()}
        consts = np.array([stream(seed, "env-phase", prn).random(3)
                           for prn in range(1, n_sat + 1)])
        self.theta0 = 2.0 * np.pi * consts[:, 0]
        z = np.column_stack([gauss_markov(stream(seed, "env-kappa", prn), n, m.step_m,
                                          m.kappa_corr_m) for prn in range(1, n_sat + 1)])
        facade = (self.building["left"] > 0.0) | (self.building["right"] > 0.0)
        lo = np.where(facade, m.kappa_facade_min, m.kappa_range[0])[:, None]
        self.kappa = lo + (m.kappa_range[1] - lo) * ndtr(z)
        self.kappa_cycles = np.vstack([np.zeros((1, n_sat)), np.cumsum(
            0.5 * (self.kappa[1:] + self.kappa[:-1]) * m.step_m, axis=0)]) / GPS_L1_WAVELENGTH
        lo, hi = m.static_fading_hz
        self.static_hz = lo + (hi - lo) * consts[:, 2]
        self.facades = [Facades(seed, side, length_m + 2.0 * m.step_m, m.facades)
                        for side in (0, 1)]

    def _outage_boost(self, s: np.ndarray, outages: np.ndarray) -> np.ndarray:
        m = self.model
        boost = np.zeros_like(s)
        for where, duration in np.asarray(outages, float).reshape(-1, 2):
            if duration >= m.outage_min_s:
                boost += m.outage_boost * np.exp(-np.abs(s - where) / m.outage_length_m)
        return np.minimum(boost, 2.0 * m.outage_boost)

    def _mask(self, z: np.ndarray, z0: float) -> np.ndarray:
        return np.clip((z - z0) / (2.5 - z0), 0.0, 1.0) ** self.model.mask_shape

    def sample(self, s: np.ndarray, t: np.ndarray, speed: np.ndarray, heading_deg: np.ndarray,
               elevation_deg: np.ndarray, azimuth_deg: np.ndarray,
               sat_index: np.ndarray) -> EnvironmentSample:
        """Environment of measurement rows.

        Parameters
        ----------
        s : travelled distance, m; t : time since the start, s; speed : m/s;
        heading_deg : vehicle heading, deg from north clockwise;
        elevation_deg, azimuth_deg : satellite direction, deg;
        sat_index : column (PRN - 1) of each row.
        """
        m = self.model
        step = m.step_m
        beta = np.radians(azimuth_deg - heading_deg)
        right = np.sin(beta) >= 0.0
        across = np.abs(np.sin(beta))
        e_build = np.where(right, sample_grid(self.building["right"], step, s),
                           sample_grid(self.building["left"], step, s))
        e_tree = np.where(right, sample_grid(self.trees["right"], step, s),
                          sample_grid(self.trees["left"], step, s))
        b_mask = np.degrees(np.arctan(np.tan(np.radians(e_build)) * across))
        t_mask = np.degrees(np.arctan(np.tan(np.radians(e_tree)) * across))
        field = {k: sample_grid(v, step, s, sat_index) for k, v in self.fields.items()}

        behind_building = elevation_deg < b_mask
        margin = elevation_deg - b_mask
        diffracted = (~behind_building) & (b_mask > 0.0) & (margin < m.diffraction_zone_deg)
        in_trees = (~behind_building) & (elevation_deg < t_mask)
        e_opposite = np.where(right, sample_grid(self.building["left"], step, s),
                              sample_grid(self.building["right"], step, s))
        opposite_mask = np.degrees(np.arctan(np.tan(np.radians(e_opposite)) * across))
        # a specular reflection needs the facade across the road to cover the mirrored ray
        reflected = (elevation_deg < opposite_mask) & (field["nlos_avail"] > -0.6745)
        state = np.full(s.shape, LOS, np.int8)
        state[in_trees | diffracted] = SHADOWED
        state[behind_building & reflected] = NLOS
        state[behind_building & ~reflected] = BLOCKED

        foliage = m.foliage_median_db * np.exp(m.foliage_sigma_ln * field["foliage"])
        atten = np.where(in_trees, foliage, 0.0)
        atten = atten + np.where(diffracted, m.diffraction_db
                                 * (1.0 - margin / m.diffraction_zone_deg), 0.0)
        obstacle = np.clip((field["obstacle"] - m.obstacle_threshold) / 0.5, 0.0, 1.0)
        atten = atten + m.obstacle_db * obstacle
        nlos = state == NLOS
        nlos_delay, nlos_loss, reflector = self._reflection(s, right, across, elevation_deg,
                                                            nlos, field["nlos_loss"])
        direct_loss = atten.copy()
        atten = atten + nlos_loss

        near = (b_mask > 0.0) | (t_mask > 0.0)
        k_db = (m.k_base_db + m.k_per_deg * elevation_deg - m.k_obstructed_db * near
                + m.k_sigma_db * field["k"])
        alpha = np.minimum(10.0 ** ((direct_loss - k_db) / 20.0), m.alpha_max)
        alpha = np.where(nlos, m.nlos_diffuse_alpha, alpha)
        tau = m.los_delay_median_m * np.exp(m.los_delay_sigma_ln * field["los_delay"])
        open_sky = self._open(s)
        if open_sky.any():
            horizon = float(antenna_gain_dbic(np.array(0.0), self.budget))
            a_g, tau_g = ground_reflection(elevation_deg[open_sky], horizon,
                                           antenna_gain_dbic(elevation_deg[open_sky], self.budget),
                                           m.ground, m.facades)
            alpha[open_sky] = np.minimum(a_g * 10.0 ** (direct_loss[open_sky] / 20.0),
                                         m.alpha_max)
            tau[open_sky] = tau_g
        kappa = sample_grid(self.kappa, step, s, sat_index)
        cycles = sample_grid(self.kappa_cycles, step, s, sat_index)
        static = self.static_hz[sat_index]
        theta = self.theta0[sat_index] + 2.0 * np.pi * (cycles + static * t)
        fading = kappa * speed / GPS_L1_WAVELENGTH + static
        return EnvironmentSample(state, atten, alpha, tau, nlos_delay, reflector, theta, fading)

    def _open(self, s: np.ndarray) -> np.ndarray:
        """No building or tree line on either side of the road at ``s``."""
        step = self.model.step_m
        masks = [sample_grid(f[side], step, s) for f in (self.building, self.trees)
                 for side in ("left", "right")]
        return np.all(np.stack(masks) <= 0.0, axis=0)

    def _reflection(self, s, right, across, elevation_deg, nlos, scatter):
        """Excess path (m), loss (dB) and reflector id of the NLOS rows (0, 0, -1 elsewhere).

        The satellite behind the building on one side is seen off the facade on the other.
        """
        delay, loss = np.zeros(s.shape), np.zeros(s.shape)
        reflector = np.full(s.shape, -1, np.int64)
        for side, facades in enumerate(self.facades):  # 0 left, 1 right
            rows = np.flatnonzero(nlos & (right == (side == 0)))
            seg = facades.segment(s[rows])
            delay[rows], loss[rows] = facades.reflect(seg, elevation_deg[rows], across[rows])
            loss[rows] = np.maximum(loss[rows] + self.model.nlos_scatter_db * scatter[rows], 0.0)
            reflector[rows] = side * len(self.facades[0].ends) + seg
        return delay, loss, reflector
