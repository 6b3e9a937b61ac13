"""Replay physics modules: random streams, processes, clock, multipath, loops, wind-up."""

from __future__ import annotations

import numpy as np
import pytest

from bcead.constants import GPS_L1_WAVELENGTH
from bcead.replay import clock, multipath, processes, tracking, windup
from bcead.replay.signal import nominal_cn0


def test_named_streams_are_reproducible_and_independent():
    a = processes.stream(3, "code-thermal", 1).normal(size=5)
    assert np.array_equal(a, processes.stream(3, "code-thermal", 1).normal(size=5))
    assert not np.array_equal(a, processes.stream(3, "code-thermal", 2).normal(size=5))
    assert not np.array_equal(a, processes.stream(4, "code-thermal", 1).normal(size=5))
    assert not np.array_equal(a, processes.stream(3, "phase-thermal", 1).normal(size=5))


def test_gauss_markov_has_unit_variance_and_exponential_correlation():
    x = processes.gauss_markov(np.random.default_rng(0), 200_000, 0.1, 1.0)
    assert x.std() == pytest.approx(1.0, abs=0.03)
    lag = 10  # 1 s = one correlation time
    assert np.corrcoef(x[:-lag], x[lag:])[0, 1] == pytest.approx(np.exp(-1.0), abs=0.03)


def test_run_length_and_group_cumsum():
    assert processes.run_length(np.array([1, 1, 0, 1, 1, 1], bool)).tolist() == [1, 2, 0, 1, 2, 3]
    out = processes.group_cumsum(np.array([1, 1, 1, 5, 1]), np.array([1, 0, 0, 1, 0], bool))
    assert out.tolist() == [1, 2, 3, 5, 6]


def test_tcxo_clock_drift_random_walk_matches_h_minus_2():
    model = clock.ClockModel(drift_sigma=0.0, bias_sigma=0.0)
    ends = np.array([clock.simulate_clock(np.random.default_rng(k), 1001, 0.1, model)[1][-1]
                     for k in range(300)])
    expected = 2 * np.pi**2 * model.h_2 * 100.0  # drift variance after 100 s
    assert ends.var() == pytest.approx(expected, rel=0.25)


def test_dll_multipath_envelope_regions_and_bias():
    alpha = np.full(3, 0.5)
    # beyond 1 + D/2 chips the reflection does not reach the correlators
    assert np.allclose(multipath.dll_error_chips(alpha, np.full(3, 1.6), np.zeros(3), 1.0), 0.0)
    # short delays: zero mean over the phase; long (D/2 .. 1 - D/2): positive mean
    assert multipath.dll_mean_error_chips(np.array(0.5), np.array(0.05), 0.2) == \
        pytest.approx(0.0, abs=1e-6)
    long_mean = multipath.dll_mean_error_chips(np.array(0.5), np.array(0.5), 0.2)
    assert long_mean == pytest.approx(0.1 * (1 - np.sqrt(1 - 0.25)), rel=1e-6)
    # a narrower correlator bounds the long-delay error more tightly
    wide = np.abs(multipath.dll_error_chips(alpha, np.full(3, 0.5), np.zeros(3), 1.0))
    narrow = np.abs(multipath.dll_error_chips(alpha, np.full(3, 0.5), np.zeros(3), 0.2))
    assert (narrow < wide).all()


def test_phase_multipath_bounded_by_quarter_wavelength():
    rng = np.random.default_rng(1)
    alpha = rng.uniform(0, 0.99, 10_000)
    theta = rng.uniform(0, 2 * np.pi, 10_000)
    psi = multipath.phase_multipath_rad(alpha, theta, np.zeros(10_000), 15.0)
    assert np.all(np.abs(psi) <= np.arcsin(alpha) + 1e-12)
    assert np.abs(psi).max() * GPS_L1_WAVELENGTH / (2 * np.pi) < GPS_L1_WAVELENGTH / 4


def test_degraded_loops_are_noisier_and_lose_lock_earlier():
    lq, hq = tracking.VARIANTS["lq"], tracking.VARIANTS["hq"]
    cn0 = np.array([30.0, 40.0, 50.0])
    assert (lq.code_sigma_m(cn0) > hq.code_sigma_m(cn0)).all()
    assert np.all(np.diff(lq.code_sigma_m(cn0)) < 0)
    assert lq.tracking_threshold_dbhz() > hq.tracking_threshold_dbhz()
    weak = np.array([28.0, 32.0])
    assert (lq.mean_time_to_slip_s(weak) < hq.mean_time_to_slip_s(weak)).all()
    # 45 dB-Hz, B = 2 Hz, D = 0.5 chip, T = 20 ms: 1.16 m (Kaplan & Hegarty 8.5)
    assert hq.code_sigma_m(np.array(45.0)) == pytest.approx(1.16, abs=0.02)
    # lq: B = 20 Hz, D = 1 chip, T = 1 ms: 5.4 m at 45 dB-Hz, about 4.6 times hq
    assert lq.code_sigma_m(np.array(45.0)) == pytest.approx(5.38, abs=0.05)
    assert hq.carrier_aided and not lq.carrier_aided


def test_lock_detectors_of_the_sdr():
    """The channel is dropped by the C/N0 detector (25 dB-Hz) or the carrier-lock indicator
    (mean cos(2 dphi) = exp(-2 sigma^2) below 0.7), whichever is reached first."""
    lq, hq = tracking.VARIANTS["lq"], tracking.VARIANTS["hq"]
    assert hq.tracking_threshold_dbhz() == pytest.approx(hq.cn0_min_dbhz)  # good loops: detector
    thr = lq.loop_threshold_dbhz()
    assert lq.tracking_threshold_dbhz() == pytest.approx(thr) and thr > lq.cn0_min_dbhz
    pli = np.exp(-2.0 * lq.phase_sigma_rad(np.array([thr - 0.05, thr + 0.05])) ** 2)
    assert pli[0] < lq.carrier_lock_threshold < pli[1]
    t = np.arange(0.0, 6.0, 0.1)
    vis = np.ones((len(t), 1), bool)
    cn0 = np.full((len(t), 1), 45.0)
    estimate = cn0.copy()
    estimate[20:30] = 24.0  # the receiver's C/N0 estimate dips below cn0_min
    tracked, _ = tracking.lock_state(t, vis, vis, cn0, hq, estimate)
    assert tracked[:20].all() and not tracked[20:30].any()
    assert tracking.lock_state(t, vis, vis, cn0, hq)[0].all()  # without the dip: kept


def test_smooth_gauss_markov_is_stationary_and_differentiable():
    rng = np.random.default_rng(2)
    x = processes.smooth_gauss_markov(rng, 400_000, 0.1, 3.0, 2)
    assert x.std(axis=0) == pytest.approx([1.0, 1.0], abs=0.05)
    lag = 30  # one correlation time: exp(-1) (1 + 1)
    assert np.corrcoef(x[:-lag, 0], x[lag:, 0])[0, 1] == pytest.approx(2 * np.exp(-1), abs=0.04)
    # no random-walk roughness: steps of 0.1 s are ~0.1/3 of sigma, not sqrt(2 * 0.1/3)
    rough = processes.gauss_markov(rng, 400_000, 0.1, 3.0)
    assert np.diff(x[:, 0]).std() < 0.15 * np.diff(rough).std()
    starts = np.array([processes.smooth_gauss_markov(np.random.default_rng(k), 2, 0.1, 3.0)
                       for k in range(3000)])
    assert starts.std(axis=0) == pytest.approx([1.0, 1.0], abs=0.06)  # stationary from k = 0


def test_road_parallel_reflections_fade_slowly():
    """kappa (differential Doppler / speed) is a field along the route reaching 0 (specular
    reflections off surfaces parallel to the motion), so a moving receiver sees slow fading too."""
    from bcead.replay.environment import RouteEnvironment

    env = RouteEnvironment(3, 4000.0, 4, np.zeros((0, 2)), lambda s: 1000.0 + 0.0 * s)
    kappa = env.kappa
    facade = (env.building["left"] > 0) | (env.building["right"] > 0)
    assert 0.2 < facade.mean() < 0.8  # both kinds of road on this route
    assert kappa.min() >= 0.0 and kappa.max() <= 1.6
    assert kappa[~facade].min() >= 0.2  # diffuse scatterers only: never slow
    assert 0.05 < (kappa[facade] < 0.2).mean() < 0.3  # specular facades: often slow
    # the reflection's phase advances by the integral of kappa over the distance, in cycles
    s = np.arange(0.0, 1500.0, 0.5)
    sample = env.sample(s, s / 10.0, np.full(s.shape, 10.0), np.zeros(s.shape),
                        np.full(s.shape, 40.0), np.full(s.shape, 90.0), np.zeros(s.shape, int))
    expected = np.interp(s, np.arange(len(kappa)) * 1.0, kappa[:, 0]) * 10.0 / GPS_L1_WAVELENGTH
    assert np.allclose(sample.fading_hz - env.static_hz[0], expected)


def test_lock_state_reacquires_after_dwell():
    cfg = tracking.VARIANTS["hq"]
    t = np.arange(0.0, 10.0, 0.1)
    vis = np.ones((len(t), 1), bool)
    cn0 = np.full((len(t), 1), 45.0)
    cn0[30:40] = 10.0  # a 1-s fade
    tracked, new = tracking.lock_state(t, vis, vis, cn0, cfg)
    assert tracked[:30].all() and not tracked[30:40].any()
    back = np.flatnonzero(tracked[40:, 0])[0] + 40
    assert t[back] - t[40] == pytest.approx(cfg.reacquisition_s, abs=0.11)
    assert new[0, 0] and new[back, 0] and new.sum() == 2


def test_nominal_cn0_falls_with_elevation():
    cn0 = nominal_cn0(np.array([10.0, 45.0, 90.0]))
    assert np.all(np.diff(cn0) > 0) and 38 < cn0[0] < 40 and 48 < cn0[2] < 49
    assert cn0[2] - cn0[0] == pytest.approx(9.8, abs=0.2)  # zenith to 10 deg: about 10 dB


def test_windup_follows_a_turn_of_the_vehicle():
    rx = np.array([[856514.1, -4843013.1, 4047939.8]])
    sat = np.array([[1.5e7, -1.8e7, 1.5e7]])
    sun = windup.sun_position_ecef(np.array([2032 * 604800.0 + 500000.0]))
    w = []
    for heading in (0.0, 30.0):
        fwd, left = windup.antenna_axes(rx, heading)
        w.append(windup.windup_raw(sat, rx, sun, fwd, left)[0])
    turn = np.degrees(np.angle(np.exp(1j * (w[1] - w[0]))))
    assert abs(abs(turn) - 30.0) < 10.0  # about the turn angle for a high satellite


def test_nlos_phase_keeps_lock_modulo_a_cycle():
    """At LOS <-> NLOS changes the carrier jumps by the excess-path change modulo a wavelength
    (the PLL pulls in to the nearest cycle); between changes it follows the reflection."""
    from bcead.replay.observables import tracked_nlos_phase

    lam = GPS_L1_WAVELENGTH
    rng = np.random.default_rng(4)
    n = 400
    nlos = (np.arange(n) // 50) % 2 == 1                     # alternate 5-s episodes
    excess = np.where(nlos, 20.0 + 30.0 * rng.random(n // 50).repeat(50)
                      + np.cumsum(rng.normal(0, 0.01, n)), 0.0)
    changed = np.r_[False, nlos[1:] != nlos[:-1]]
    new_lock = np.zeros(n, bool)
    new_lock[0] = True
    phase = tracked_nlos_phase(excess, changed, new_lock)
    step = np.diff(phase)
    assert np.all(np.abs(step[changed[1:]]) <= lam / 2 + 1e-9)
    assert np.allclose(step[~changed[1:]], np.diff(excess)[~changed[1:]])
    # after each episode only the drift of the excess path during it remains, in whole cycles
    after = phase[~nlos]
    assert np.allclose(after / lam, np.rint(after / lam), atol=1e-9)
    assert np.abs(after).max() < 1.0
    # a new lock starts afresh
    restart = new_lock.copy()
    restart[[200, 260]] = True
    again = tracked_nlos_phase(excess, changed, restart)
    assert again[200] == 0.0 and again[260] == pytest.approx(excess[260])


def test_fresnel_reflection_of_a_circular_wave():
    from bcead.replay.reflection import circular_reflection, permittivity

    sin_g = np.array([1e-4, 0.2, 0.5, 0.8, 1.0])
    for material in ("concrete", "brick", "glass", "wood", "medium dry ground"):
        co, cross = circular_reflection(np.full(5, permittivity(material)), sin_g)
        assert np.all(np.abs(co) ** 2 + np.abs(cross) ** 2 <= 1.0 + 1e-12)  # passive surface
        assert abs(co[0]) > 0.99 and abs(cross[0]) < 0.01   # grazing: keeps its hand
        assert abs(co[-1]) < 1e-9                           # normal incidence: reversed
        assert np.all(np.diff(np.abs(cross)) > 0)
    co, cross = circular_reflection(np.array([permittivity("metal")]), np.array([1.0]))
    assert abs(cross[0]) == pytest.approx(1.0, abs=1e-3)
    # concrete at normal incidence: |(sqrt(eta) - 1) / (sqrt(eta) + 1)| (ITU-R P.2040-1)
    eta = permittivity("concrete")
    _, cross = circular_reflection(np.array([eta]), np.array([1.0]))
    assert abs(cross[0]) == pytest.approx(abs((np.sqrt(eta) - 1) / (np.sqrt(eta) + 1)))


def test_nlos_reflection_loss_and_excess_path():
    from bcead.replay.reflection import Facades, cross_polar_discrimination_db

    xpd = cross_polar_discrimination_db(np.array([90.0, 45.0, 10.0]))
    assert np.all(np.diff(xpd) < 0) and xpd[0] > 20 and 5 < xpd[-1] < 10
    facades = Facades(seed=2, side=0, length_m=5000.0)
    assert facades.ends[-1] >= 5000.0
    rng = np.random.default_rng(0)
    s = rng.uniform(0, 5000, 20_000)
    el, across = rng.uniform(10, 60, 20_000), rng.uniform(0.3, 1.0, 20_000)
    seg = facades.segment(s)
    excess, loss = facades.reflect(seg, el, across)
    assert np.allclose(excess, 2 * facades.distance[seg] * np.cos(np.radians(el)) * across)
    assert np.percentile(loss, 1) > 2.0 and np.percentile(loss, 99) < 30.0
    assert 10.0 < np.median(loss) < 17.0
    metal = facades.material[seg] == 4
    assert np.median(loss[metal]) < np.median(loss[~metal])  # only the antenna's XPD is lost


def test_ground_reflection_is_weak_and_short_above_low_elevations():
    from bcead.replay.reflection import ground_reflection
    from bcead.replay.signal import antenna_gain_dbic

    el = np.array([10.0, 20.0, 40.0, 70.0])
    alpha, tau = ground_reflection(el, float(antenna_gain_dbic(np.array(0.0))),
                                   antenna_gain_dbic(el))
    k_db = -20 * np.log10(alpha)
    assert np.all(np.diff(k_db) > 0) and 8 < k_db[0] < 14 and k_db[2] > 25
    assert np.allclose(tau, 2 * 1.8 * np.sin(np.radians(el)))


def test_cn0_estimator_sees_the_composite_signal():
    from bcead.replay.signal import estimated_cn0

    cn0 = np.array([30.0, 40.0, 50.0])
    assert np.allclose(estimated_cn0(cn0, 0.0, 0.0, 0.0, 1.0), cn0)
    # static multipath: the estimate follows the composite power
    up = estimated_cn0(45.0, 0.3, 0.0, 0.0, 1.0)
    down = estimated_cn0(45.0, 0.3, np.pi, 0.0, 1.0)
    assert up == pytest.approx(45 + 20 * np.log10(1.3), abs=1e-6)
    assert down == pytest.approx(45 + 20 * np.log10(0.7), abs=1e-6)
    # fast fading decorrelates within the 20-ms sums and counts as noise: lower with alpha
    fast = estimated_cn0(45.0, np.array([0.05, 0.1, 0.2, 0.4]), 0.0, 80.0, 0.0)
    assert np.all(np.diff(fast) < 0) and fast[0] < 45.0 and fast[-1] < 38.0


def test_receiver_epochs_keep_the_gaps_by_default_and_can_fill_short_ones():
    from bcead.replay.scenario import ReplayOptions, Trajectory, receiver_epochs

    assert ReplayOptions().fill_gaps_s == 0.0  # issue 3: the truth's own time stamps

    tow = np.round(1000.04 + 0.1 * np.r_[np.arange(10), np.arange(13, 20), np.arange(50, 60)], 5)
    pos = np.column_stack([10.0 * tow, np.zeros_like(tow), np.full_like(tow, 6.4e6)])
    rx, reference = receiver_epochs(Trajectory(2032, tow, pos), fill_gaps_s=2.0)
    assert reference.sum() == len(tow) and (~reference).sum() == 3  # the 0.4-s gap only
    assert np.array_equal(rx.tow[reference], tow) and np.array_equal(rx.pos[reference], pos)
    assert np.allclose(rx.tow[~reference], [1001.04, 1001.14, 1001.24])
    assert np.allclose(rx.pos[~reference, 0], 10.0 * rx.tow[~reference])  # on the straight line
    same, ref = receiver_epochs(Trajectory(2032, tow, pos))
    assert ref.all() and np.array_equal(same.tow, tow)
