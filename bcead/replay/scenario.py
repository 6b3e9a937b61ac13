"""Replay orchestration: a reference trajectory in, the receiver's observations and labels out.

:func:`simulate` runs the models in order (each in its own module, each documented there):

1. kinematics of the true antenna (:mod:`~bcead.replay.kinematics`);
2. receiver clock (:mod:`~bcead.replay.clock`) on the 10-Hz grid;
3. the satellites above the 10-deg mask and their true geometry (:mod:`~bcead.replay.sky`);
4. true atmosphere = standard model + residual (:mod:`~bcead.replay.atmosphere_residual`);
5. the route environment: obstruction, foliage, reflections (:mod:`~bcead.replay.environment`);
6. C/N0 (:mod:`~bcead.replay.signal`), multipath through the loops (:mod:`~bcead.replay.multipath`);
7. lock, slips and thermal noise of the variant's loops (:mod:`~bcead.replay.tracking`);
8. the observables in the sign conventions of :mod:`bcead.obs` (:mod:`~bcead.replay.observables`).

The epoch time stamps are the reference's own; the receiver clock bias ``dt`` makes the true
receive time ``t - dt``. The antenna is taken at the reference position for that stamp: the
vehicle moves ``v dt`` (under 1 cm for |dt| < 0.5 ms at 20 m/s) meanwhile.

Gaps of the reference. The RTK reference drops epochs: 600-960 gaps per WVU drive, nearly all of
0.2-1 s, every ~1.7 s, at the same rate parked in the open (31-35 per minute) as driving
(25-31), so they are logging drops of the reference, not signal outages; plus a few RTK
outages of several seconds. By default (``fill_gaps_s = 0``, as issue 3 specifies: "10 Hz, the
truth's own time stamps, its gaps kept") the receiver's epochs are exactly the reference's.
The consequence: a table builder with the authors' 0.11-s gap rule (``bcead.model.build``,
[BCE] examples/rnx_2_gtsam.cpp) starts new carrier arcs for every satellite at every gap, as
their GPSTk chain did, so the standard path's arcs last ~1.7 s (median). ``fill_gaps_s > 0``
fills gaps of at most that length with receiver epochs on the reference's 10-Hz grid, the
antenna on a shape-preserving cubic (PCHIP) interpolation of the reference, so that lock,
arcs and the RINEX file run through them as a continuously logging receiver's would (at 20
m/s the vehicle moves 40 m in 2 s: the path is still well determined); longer outages stay
gaps. The labels say which epochs have a reference position (``reference``); only those can
be evaluated. The ``.gtsam`` writer never applies the 0.11-s rule (:mod:`~bcead.replay.
writers`).
"""

from __future__ import annotations

import dataclasses
import datetime as dt
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from bcead.constants import SECONDS_PER_WEEK
from bcead.model.ephemeris import BroadcastEphemeris
from bcead.replay.atmosphere_residual import AtmosphereResidualModel
from bcead.replay.clock import ClockModel, simulate_clock
from bcead.replay.environment import EnvironmentModel
from bcead.replay.kinematics import kinematics
from bcead.replay.observables import Scene, assemble
from bcead.replay.options import (  # noqa: F401 (re-exported)
    FILL_GAPS_S,
    IONOSPHERES,
    PERSISTENT_CODE_BIAS_CORR_S,
    ReplayKeys,
)
from bcead.replay.processes import stream
from bcead.replay.signal import LinkBudget
from bcead.replay.sky import TruthEphemeris, visible_rows
from bcead.replay.tracking import VARIANTS

GRID_STEP = 0.1
"""The receiver's output interval, s (10 Hz)."""
NOMINAL = np.array([856514.1467, -4843013.0689, 4047939.8237])
"""The authors' nominal point ("greenhouse" station), ECEF m ([BCE] examples/rnx_2_gtsam.cpp)."""


@dataclass
class Trajectory:
    """True antenna trajectory: GPS week, seconds of week (increasing) and ECEF positions."""

    week: int
    tow: np.ndarray
    pos: np.ndarray

    @property
    def t(self) -> np.ndarray:
        """Continuous GPS seconds."""
        return self.week * SECONDS_PER_WEEK + np.asarray(self.tow, dtype=float)


@dataclass(frozen=True)
class ReplayOptions(ReplayKeys):
    """Everything a replay depends on besides its inputs, variant and seed.

    The documented fields are the ``replay:`` keys of a dataset (:class:`~bcead.replay.options.
    ReplayKeys`); the model sections (clock, environment, atmosphere, link budget) are their
    modules' defaults.
    """

    variant: str = "lq"
    nominal: tuple[float, float, float] = tuple(NOMINAL)
    clock: ClockModel = field(default_factory=ClockModel)
    environment: EnvironmentModel = field(default_factory=EnvironmentModel)
    atmosphere: AtmosphereResidualModel = field(default_factory=AtmosphereResidualModel)
    budget: LinkBudget = field(default_factory=LinkBudget)


@dataclass
class Replay:
    """Result of :func:`simulate`.

    Attributes
    ----------
    observations : pandas.DataFrame
        Tracked measurements in the layout of :func:`bcead.io.rinex_obs.read_obs`.
    labels : pandas.DataFrame
        One row per visible (epoch, satellite), tracked or not: truth of every error.
    trajectory : Trajectory
    options : ReplayOptions
    seed : int
    """

    observations: pd.DataFrame
    labels: pd.DataFrame
    trajectory: Trajectory
    options: ReplayOptions
    seed: int
    meta: dict = field(default_factory=dict)


def day_of_year(week: int, tow: float) -> int:
    """Day of year (GPS calendar) of a GPS week and second."""
    when = dt.datetime(1980, 1, 6) + dt.timedelta(weeks=int(week), seconds=float(tow))
    return when.timetuple().tm_yday


def receiver_epochs(trajectory: Trajectory, fill_gaps_s: float = FILL_GAPS_S
                    ) -> tuple[Trajectory, np.ndarray]:
    """The receiver's epochs: the reference's, plus its gaps up to ``fill_gaps_s`` filled.

    Returns the trajectory of the receiver epochs (filled positions from a PCHIP interpolation
    of the reference, time stamps on its 10-Hz grid, rounded to 0.01 ms) and a mask of the
    epochs that are the reference's own.
    """
    from scipy.interpolate import PchipInterpolator

    tow = np.asarray(trajectory.tow, dtype=float)
    gap = np.diff(tow)
    steps = np.rint(gap / GRID_STEP).astype(np.int64)
    fill = (steps >= 2) & (gap <= fill_gaps_s + 1e-6)
    if not fill.any():
        return trajectory, np.ones(len(tow), bool)
    where = np.flatnonzero(fill)
    k = np.concatenate([np.arange(1, steps[i]) for i in where])
    start = np.repeat(tow[where], steps[where] - 1)
    new_tow = np.round(start + k * GRID_STEP, 5)
    new_pos = PchipInterpolator(tow, np.asarray(trajectory.pos, dtype=float), axis=0)(new_tow)
    all_tow = np.concatenate([tow, new_tow])
    order = np.argsort(all_tow, kind="stable")
    pos = np.concatenate([np.asarray(trajectory.pos, dtype=float), new_pos])[order]
    reference = np.r_[np.ones(len(tow), bool), np.zeros(len(new_tow), bool)][order]
    return Trajectory(trajectory.week, all_tow[order], pos), reference


def simulate(trajectory: Trajectory, nav, *, precise=None, dcb=None, seed: int = 0,
             options: ReplayOptions = ReplayOptions()) -> Replay:
    """Replay a trajectory as the variant's receiver would have observed it.

    Parameters
    ----------
    trajectory : Trajectory
        True antenna positions at the receiver's epochs.
    nav : bcead.io.nav.BroadcastNav
        Broadcast navigation data (the receiver's ephemeris and Klobuchar coefficients).
    precise : bcead.model.ephemeris.PreciseEphemeris, optional
        Precise orbits and clocks used as the satellites' truth where available.
    dcb : dict, optional
        ``{"P1-P2": {sat: ns}, "P1-C1": {sat: ns}}``: the true satellite code biases of C1
        (otherwise ``c TGD`` of the broadcast message).
    seed : int
        The one seed of every random process.
    options : ReplayOptions
        Variant and model parameters.
    """
    if options.variant not in VARIANTS:
        raise ValueError(f"variant must be one of {sorted(VARIANTS)}, got {options.variant!r}")
    if options.ionosphere not in IONOSPHERES:
        raise ValueError(f"ionosphere must be one of {IONOSPHERES}, got {options.ionosphere!r}")
    if len(trajectory.tow) < 2 or np.any(np.diff(trajectory.t) <= 0):
        raise ValueError("the trajectory needs at least two epochs with increasing time stamps")
    receiver, reference = receiver_epochs(trajectory, options.fill_gaps_s)
    t, pos = receiver.t, np.asarray(receiver.pos, dtype=float)
    broadcast = BroadcastEphemeris(nav)
    truth = TruthEphemeris(broadcast, precise, t_ref=float(t[len(t) // 2]))
    grid = np.rint((t - t[0]) / GRID_STEP).astype(np.int64)
    bias, drift = simulate_clock(stream(seed, "clock"), int(grid[-1]) + 1, GRID_STEP,
                                 options.clock)
    kin = kinematics(t, pos)
    sky = visible_rows(truth, broadcast, t, pos, bias[grid], options.mask_deg)
    scene = Scene(trajectory=receiver, reference=reference, grid=grid, bias=bias[grid],
                  drift=drift[grid], kin=kin, sky=sky, truth=truth, nav=nav, dcb=dcb, seed=seed,
                  options=options, doy=day_of_year(trajectory.week, float(trajectory.tow[0])))
    observations, labels, meta = assemble(scene)
    meta.update(truth_source=Path(str(truth.source)).name,
                clock_reference_offset_s=truth.clock_offset_s,
                filled_epochs=int((~reference).sum()))
    return Replay(observations, labels, trajectory, options, int(seed), meta)


def replay_options(keys: ReplayKeys | None = None, **changes) -> ReplayOptions:
    """The :class:`ReplayOptions` of a dataset's ``replay:`` keys (default: the defaults) with
    ``changes`` (e.g. ``variant``) over them."""
    values = {} if keys is None else {f.name: getattr(keys, f.name)
                                      for f in dataclasses.fields(ReplayKeys)}
    return ReplayOptions(**{**values, **changes})
