"""The compiled kernels equal, bit for bit, the numpy formulations they replace (written out here
as the references), so no committed result moves when the hot path is compiled."""

from __future__ import annotations

import numpy as np
import pytest

from bcead.constants import C_LIGHT, OMEGA_E
from bcead.core import compiled


def _spread(rng: np.random.Generator, shape) -> np.ndarray:
    """Values over twelve orders of magnitude and both signs: rounding shows in every sum."""
    return rng.standard_normal(shape) * 10.0 ** rng.uniform(-6, 6, shape)


def _segments(rng: np.random.Generator, lengths: np.ndarray) -> np.ndarray:
    return np.r_[0, np.cumsum(lengths)[:-1]].astype(np.int64)


@pytest.mark.parametrize("n", [*range(0, 140), 255, 256, 257, 1000, 4097, 100_003])
def test_pairwise_sum_is_numpys_sum(n: int) -> None:
    a = _spread(np.random.default_rng(n), n + 5)
    expected = np.add.reduce(a[3: 3 + n]) if n else -0.0
    assert compiled.pairwise_sum(a, 3, n) == expected


@pytest.mark.parametrize("gradient", [True, False])
@pytest.mark.parametrize("phase", [True, False])
@pytest.mark.parametrize("n_m", [4, 5, 7])
def test_epoch_sums_equal_reduceat_of_the_product_rows(gradient: bool, phase: bool,
                                                        n_m: int) -> None:
    rng = np.random.default_rng(n_m)
    lengths = rng.choice([1, 2, 5, 8, 9, 16, 17, 130, 300], 120)   # every branch of the sums
    starts = _segments(rng, lengths)
    N = int(lengths.sum())
    hT, e = _spread(rng, (n_m, N)), _spread(rng, (N, 2 if phase else 1))
    w00, w01, w10, w11 = rng.uniform(0.1, 5, N), _spread(rng, N), _spread(rng, N), _spread(rng, N)
    if phase:                                      # the numpy form of the weights
        total, coupling = w00 + 2.0 * w01 + w11, w01 + w11
        we_phase = w10 * e[:, 0] + w11 * e[:, 1]
        we = (w00 * e[:, 0] + w01 * e[:, 1]) + we_phase
    else:
        w01 = w10 = w11 = w00
        total, we = w00, w00 * e[:, 0]
    ti, tj = np.tril_indices(n_m)
    free = (ti != 3) & (tj != 3)
    pair_i, pair_j = ti[free].astype(np.intp), tj[free].astype(np.intp)
    rows = [hT * total] + [(hT[i] * total) * hT[j] for i, j in zip(pair_i, pair_j, strict=True)]
    rows = np.vstack([*rows, hT * we] if gradient else rows)
    expected = np.add.reduceat(rows, starts, axis=1)
    residual = e if gradient else np.empty((0, e.shape[1]))
    for chunks in (np.array([0, len(starts)]), np.unique(np.r_[0, 3, 50, 51, 90, len(starts)])):
        width = int(np.max(np.diff(np.r_[starts, N][chunks])))
        out = np.full((len(rows) + 2, len(starts)), np.nan)
        got_coupling, got_phase = np.empty(N if phase else 0), np.empty(N if phase else 0)
        compiled.weighted_epoch_sums(hT, w00, w01, w10, w11, residual, phase, True, pair_i,
                                    pair_j, starts, chunks, np.empty((len(rows), width)),
                                    np.empty((2, width)), out, got_coupling, got_phase)
        np.testing.assert_array_equal(out[: len(rows)], expected)
        assert np.isnan(out[len(rows):]).all()
        if phase:
            np.testing.assert_array_equal(got_coupling, coupling)
            if gradient:
                np.testing.assert_array_equal(got_phase, we_phase)
    gradient_only = np.empty((n_m, len(starts)))
    compiled.weighted_epoch_sums(hT, w00, w01, w10, w11, e, phase, False, pair_i, pair_j, starts,
                                chunks, np.empty((n_m, N)), np.empty((2, N)), gradient_only,
                                np.empty(0), np.empty(N if phase else 0))
    np.testing.assert_array_equal(gradient_only, np.add.reduceat(hT * we, starts, axis=1))


def test_lay_out_places_the_work_buffer_and_the_couplings() -> None:
    rng = np.random.default_rng(4)
    n_m, N, bits = 5, 40, 3
    hT, coupling, work = _spread(rng, (n_m, N)), _spread(rng, N), _spread(rng, 30)
    source = rng.integers(0, len(work), 300)
    ae = rng.choice(len(source), n_m * N, replace=False)
    m, k = np.divmod(np.arange(n_m * N), n_m)
    source[ae] = -((m << bits) | k) - 1
    const = _spread(rng, int((source >= 0).sum()))
    expected = np.empty(len(source))
    expected[source >= 0] = work[source[source >= 0]] + const
    expected[ae] = hT[k, m] * coupling[m] + 0.0
    values = np.full(len(source), np.nan)
    compiled.lay_out(work, source.astype(np.int32), const, hT, coupling, bits, values)
    np.testing.assert_array_equal(values, expected)
    sums = np.empty(7)
    arcs = rng.integers(0, 7, N)
    compiled.arc_sums(arcs, coupling, sums)
    np.testing.assert_array_equal(sums, np.bincount(arcs, coupling, minlength=7))


@pytest.mark.parametrize("sagnac", [True, False])
@pytest.mark.parametrize("dim", [1, 2])
def test_ranges_equal_the_numpy_linearisation(sagnac: bool, dim: int) -> None:
    rng = np.random.default_rng(dim)
    n_e, n_s, N = 30, 6, 200                       # state: position, clock, tropo, one ISB
    flat = np.concatenate([rng.normal(4e6, 1e3, (n_e, 3)), rng.normal(0, 30, (n_e, 3))],
                          axis=1).ravel()
    epoch = np.sort(rng.integers(0, n_e, N))
    cols = (epoch * n_s)[None, :] + np.arange(n_s)[:, None]
    sat_t = rng.normal(0, 2e7, (3, N))
    tail_t = rng.uniform(0, 3, (n_s - 3, N))
    isb = rng.random(N) < 0.4
    isb_flat = np.where(isb, epoch * n_s + 5, -1)
    amb, arc = rng.normal(0, 5, 12), rng.integers(0, 12, N).astype(np.int32)
    z = rng.normal(2e7, 1e3, (N, dim))
    hT, r = np.empty((n_s, N)), np.empty((N, dim))
    omega = OMEGA_E if sagnac else 0.0
    compiled.ranges(flat, (epoch * n_s).astype(np.int32), sat_t, tail_t, omega, C_LIGHT,
                   np.where(isb, 5, -1).astype(np.int32), tail_t[1], 4, amb, arc, z, hT, r)
    px, py, pz = (flat[cols[k]] for k in range(3))
    sx, sy, sz = sat_t
    dx, dy, dz = px - sx, py - sy, pz - sz
    rng_ = np.sqrt((dx * dx + dz * dz) + dy * dy)
    h = np.vstack([dx / rng_, dy / rng_, dz / rng_, tail_t])
    if sagnac:
        rng_ = rng_ + OMEGA_E * (sx * py - sy * px) / C_LIGHT
        h[0] -= OMEGA_E * sy / C_LIGHT
        h[1] += OMEGA_E * sx / C_LIGHT
    rest = flat[cols[3]]
    rest[isb] += flat[isb_flat[isb]]
    rest += tail_t[1] * flat[cols[4]]
    pred = rng_ + rest
    expected = [pred - z[:, 0]] + ([(pred + amb[arc]) - z[:, 1]] if dim == 2 else [])
    np.testing.assert_array_equal(hT, h)
    np.testing.assert_array_equal(r, np.stack(expected, axis=1))


@pytest.mark.parametrize("dim", [1, 2])
def test_mahalanobis_and_gaussian_cost_equal_numpy(dim: int) -> None:
    rng = np.random.default_rng(dim)
    N = 10_007
    e, shift = _spread(rng, (N, dim)), _spread(rng, (N, dim))
    w00, w01, w11 = rng.uniform(0.1, 5, N), rng.uniform(-1, 1, N), rng.uniform(0.1, 5, N)
    out = np.empty(N)
    compiled.mahalanobis(e, np.zeros((0, dim)), w00, w01, w11, out)
    if dim == 1:
        expected = w00 * e[:, 0] ** 2
    else:
        e0, e1 = e[:, 0], e[:, 1]
        expected = w00 * e0 * e0 + 2.0 * w01 * e0 * e1 + w11 * e1 * e1
    np.testing.assert_array_equal(out, expected)
    shifted = e + shift
    compiled.mahalanobis(e, shift, w00, w01, w11, out)
    cost = compiled.gaussian_cost(e, shift, w00, w01, w11)
    compiled.mahalanobis(shifted, np.zeros((0, dim)), w00, w01, w11, expected)
    np.testing.assert_array_equal(out, expected)
    assert cost == 0.5 * float(expected.sum())


def test_prior_terms_equal_numpy() -> None:
    rng = np.random.default_rng(5)
    n_e, n_s, n_amb = 301, 5, 17
    x = _spread(rng, n_e * n_s + n_amb)
    mean0, var0 = _spread(rng, n_s), rng.uniform(0.1, 9, n_s)
    rw_var = rng.uniform(0.01, 4, (n_e - 1, n_s))
    rw_var[:, 4] = np.inf                          # a state the random walk does not govern
    amb_mean, amb_var = _spread(rng, n_amb), rng.uniform(1, 99, n_amb)
    cut = n_e * n_s
    states = x[:cut].reshape(n_e, n_s)
    total = np.sum((states[0] - mean0) ** 2 / var0)
    total += np.sum(np.diff(states, axis=0) ** 2 / rw_var)
    total += np.sum((x[cut:] - amb_mean) ** 2 / amb_var)
    args = (x, n_s, mean0, var0, rw_var, amb_mean, amb_var)
    assert compiled.prior_cost(*args) == 0.5 * float(total)
    grad = np.zeros(len(x))
    grad[:n_s] += (states[0] - mean0) / var0
    step = np.diff(states, axis=0) / rw_var
    grad[: cut - n_s] -= step.ravel()
    grad[n_s:cut] += step.ravel()
    grad[cut:] += (x[cut:] - amb_mean) / amb_var
    out = np.empty(len(x))
    compiled.prior_gradient(*args, out)
    np.testing.assert_array_equal(out, grad)
    sums, amb, we_phase = _spread(rng, (4, n_e)), rng.integers(0, n_amb, 900), _spread(rng, 900)
    g = np.empty(len(x))
    g_epochs = g[:cut].reshape(n_e, n_s)
    g_epochs[:, 4:] = 0.0
    g_epochs[:, :4] = -sums.T
    g[cut:] = -np.bincount(amb, we_phase, minlength=n_amb)
    compiled.gradient_values(sums, n_s, amb, we_phase, grad, out)
    np.testing.assert_array_equal(out, g - grad)


def test_largest_step_equals_numpy_and_keeps_nan() -> None:
    rng = np.random.default_rng(6)
    delta = _spread(rng, 50 * 6 + 9)
    steps = delta[:300].reshape(50, 6)
    expected = float(np.max(np.sum(steps[:, :3] ** 2, axis=1), initial=0.0))
    assert compiled.largest_step(delta, 50, 6) == expected
    assert compiled.largest_step(delta, 0, 6) == 0.0
    delta[7] = np.nan
    assert np.isnan(compiled.largest_step(delta, 50, 6))


def test_add_at_equals_numpy_add_at() -> None:
    rng = np.random.default_rng(4)
    pos = rng.integers(0, 50, 400)           # with repeats, as the motion pattern has
    add = rng.normal(size=400)
    expected = rng.normal(size=50)
    values = expected.copy()
    np.add.at(expected, pos, add)
    compiled.add_at(values, pos, add)
    assert np.array_equal(values, expected)
