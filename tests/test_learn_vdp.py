"""The libcluster-style variational DP-GMM: recovery, exact free energy, determinism, edge cases."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy.special import gammaln, multigammaln
from sklearn.exceptions import ConvergenceWarning

from bcead.errors import InputError
from bcead.learn import _vb, _vb_kernels, fit_vdp
from bcead.learn._checks import make_prior
from bcead.learn.vdp import principal_axis


def libcluster_vdp(x, **options):
    """fit_vdp pass for pass as libcluster (relative tolerance, no kd-tree cells)."""
    return fit_vdp(x, **{"tol_mode": "relative", "cell_size": None, **options})


def _mixture(rng, weights, means, covs, n):
    counts = np.round(np.asarray(weights) * n).astype(int)
    parts = [
        rng.multivariate_normal(m, c, size=k) for m, c, k in zip(means, covs, counts, strict=True)
    ]
    truth = np.repeat(np.arange(len(counts)), counts)
    return np.vstack(parts), truth


def _match(fit_means, true_means):
    """Index of the fitted cluster nearest to every true mean."""
    d = np.linalg.norm(fit_means[None, :, :] - np.asarray(true_means)[:, None, :], axis=2)
    return d.argmin(axis=1)


def test_recovers_three_separated_2d_components():
    rng = np.random.default_rng(0)
    w = [0.5, 0.3, 0.2]
    mu = [[0.0, 0.0], [8.0, 0.0], [0.0, 9.0]]
    cov = [np.diag([1.0, 0.5]), [[2.0, 0.8], [0.8, 1.0]], np.diag([0.3, 1.5])]
    x, truth = _mixture(rng, w, mu, cov, 3000)
    fit = libcluster_vdp(x)
    assert fit.n_components == 3
    idx = _match(fit.means, mu)
    assert sorted(idx) == [0, 1, 2]
    np.testing.assert_allclose(fit.weights_normalized[idx], w, atol=0.01)
    np.testing.assert_allclose(fit.counts[idx], np.array(w) * 3000, atol=3)
    np.testing.assert_allclose(fit.means[idx], mu, atol=0.15)
    for k, c in zip(idx, cov, strict=True):
        np.testing.assert_allclose(fit.covariances[k], c, atol=0.2, rtol=0.12)
    # hard labels agree with the generating components (up to the label permutation)
    assert (idx[truth] == fit.labels).mean() > 0.995
    assert np.all(np.diff(fit.counts) <= 0)  # ordered by descending count


def test_recovers_four_components_in_4d():
    rng = np.random.default_rng(1)
    w = [0.4, 0.25, 0.2, 0.15]
    mu = np.array([[0, 0, 0, 0], [6, 0, 0, 0], [0, 6, 0, 6], [0, 0, 7, -5]], dtype=float)
    a = rng.normal(size=(4, 4, 4)) * 0.3
    cov = [np.eye(4) * 0.5 + ai @ ai.T for ai in a]
    x, _ = _mixture(rng, w, mu, cov, 4000)
    fit = libcluster_vdp(x)
    assert fit.n_components == 4
    idx = _match(fit.means, mu)
    np.testing.assert_allclose(fit.weights_normalized[idx], w, atol=0.01)
    np.testing.assert_allclose(fit.means[idx], mu, atol=0.15)
    for k, c in zip(idx, cov, strict=True):
        np.testing.assert_allclose(fit.covariances[k], c, atol=0.15)


def test_single_gaussian_stays_one_cluster():
    rng = np.random.default_rng(2)
    cov = [[4.0, 1.5, 0.0], [1.5, 1.0, 0.2], [0.0, 0.2, 0.5]]
    x = rng.multivariate_normal([1.0, -2.0, 3.0], cov, size=3000)
    fit = libcluster_vdp(x)
    assert fit.n_components == 1
    # one pseudo-count of shrinkage toward m0 = 0 and the 3*I prior scale, as libcluster reports
    np.testing.assert_allclose(fit.means[0], x.sum(axis=0) / (len(x) + 1), rtol=1e-10)
    np.testing.assert_allclose(fit.covariances[0], cov, atol=0.12)


def test_gnss_outlier_cluster_hq_drive1_like():
    """85 % N(0, diag(1.6, 1.7e-4)) + 15 % N(0, diag(23, 7.7e-4)): two clusters (ref. 4.5)."""
    rng = np.random.default_rng(3)
    covs = [np.diag([1.6, 1.7e-4]), np.diag([23.0, 7.7e-4])]
    x, _ = _mixture(rng, [0.85, 0.15], [[0, 0], [0, 0]], covs, 100_000)
    fit = libcluster_vdp(x)  # libcluster's prior: W0^-1 = 2 I m^2
    assert fit.n_components == 2
    np.testing.assert_allclose(fit.weights_normalized, [0.85, 0.15], atol=0.04)
    var = np.diagonal(fit.covariances, axis1=1, axis2=2)
    np.testing.assert_allclose(var[:, 0], [1.6, 23.0], rtol=0.2)
    # the 2 I prior inflates the phase variance by about 2 / N_k
    # ([BCE] 3rdparty/LibCluster/src/cluster.cpp)
    inflated = (np.array([1.7e-4, 7.7e-4]) * fit.counts + 2.0) / (fit.counts + 2.0)
    np.testing.assert_allclose(var[:, 1], inflated, rtol=0.15)
    # with a negligible prior the generating parameters come back closely
    weak = libcluster_vdp(x, w0_inv_scale=1e-6, tol=1e-8)
    assert weak.n_components == 2
    np.testing.assert_allclose(weak.weights_normalized, [0.85, 0.15], atol=0.01)
    for k in range(2):
        np.testing.assert_allclose(np.diag(weak.covariances[k]), np.diag(covs[k]), rtol=0.05)


def test_free_energy_is_exact_for_one_cluster():
    """With q fixed to one cluster the VB posterior is exact, so -F is the log evidence."""
    rng = np.random.default_rng(4)
    x = rng.normal(size=(50, 3)) * [1.0, 2.0, 0.5] + [1.0, 0.0, -1.0]
    n, d = x.shape
    prior = make_prior(d, alpha=1.7, beta0=0.8, nu0=4.5, w0_inv_scale=1.3, m0=[0.5, 0.0, 0.1])
    design = _vb.Design(x)
    res = _vb.vbem(design, np.ones((1, n)), prior.shifted(design.offset), tol=1e-12, max_iter=3)
    beta_n, nu_n = prior.beta0 + n, prior.nu0 + n
    xbar = x.mean(axis=0)
    scatter = (x - xbar).T @ (x - xbar)
    iw_n = (
        prior.iw0 + scatter + prior.beta0 * n / beta_n * np.outer(xbar - prior.m0, xbar - prior.m0)
    )
    log_evidence = (
        -0.5 * n * d * np.log(np.pi)
        + multigammaln(nu_n / 2, d)
        - multigammaln(prior.nu0 / 2, d)
        + 0.5 * prior.nu0 * np.linalg.slogdet(prior.iw0)[1]
        - 0.5 * nu_n * np.linalg.slogdet(iw_n)[1]
        + 0.5 * d * np.log(prior.beta0 / beta_n)
    )
    a = prior.alpha2  # p(all in cluster 1) = E[v_1^N] under Beta(1, alpha)
    log_p_z = np.log(a) + gammaln(n + 1) + gammaln(a) - gammaln(n + 1 + a)
    np.testing.assert_allclose(res.free_energy, -(log_evidence + log_p_z), rtol=1e-12)


def test_free_energy_never_increases_during_vbem():
    rng = np.random.default_rng(5)
    x, _ = _mixture(
        rng, [0.5, 0.3, 0.2], [[0, 0], [3, 0], [0, 3]], [np.eye(2), np.eye(2), np.eye(2)], 2000
    )
    design = _vb.Design(x)
    prior = make_prior(2, alpha=1.0, beta0=1.0, nu0=None, w0_inv_scale=1.0, m0=0.0)
    q = rng.dirichlet(np.ones(5), size=len(x)).T  # five random soft clusters
    res = _vb.vbem(design, q, prior.shifted(design.offset), tol=1e-12, max_iter=300)
    trace = np.array(res.trace)
    assert len(trace) > 20
    assert np.all(np.diff(trace) <= 1e-9 * np.abs(trace[1:]))


def test_deterministic_and_row_order_invariant():
    rng = np.random.default_rng(6)
    x, _ = _mixture(
        rng, [0.6, 0.4], [[0, 0, 0], [5, 5, 0]], [np.eye(3), np.diag([2.0, 0.5, 1.0])], 1500
    )
    a, b = libcluster_vdp(x), libcluster_vdp(x)
    for name in ("labels", "weights", "means", "covariances", "counts"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.free_energy == b.free_energy
    perm = rng.permutation(len(x))
    c = libcluster_vdp(x[perm])
    assert c.n_components == a.n_components
    np.testing.assert_allclose(c.means, a.means, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(c.covariances, a.covariances, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(c.labels, a.labels[perm])


@pytest.mark.parametrize(
    "x",
    [
        np.zeros((1, 2)),
        np.array([[0.0, 1.0], [2.0, 0.5], [1.0, 1.0]]),
        np.full((40, 3), 3.25),
        np.column_stack([np.linspace(-1, 1, 30), np.full(30, 7.0)]),
        np.array([1.0, 2.0, 2.5, 40.0]),
    ],
    ids=["N=1", "N=3", "identical", "constant-column", "1-D"],
)
def test_small_and_degenerate_inputs(x):
    fit = libcluster_vdp(x)
    assert fit.n_components >= 1
    assert len(fit.labels) == len(np.atleast_1d(x))
    for arr in (fit.weights, fit.means, fit.covariances, fit.counts):
        assert np.isfinite(arr).all()
    assert np.isfinite(fit.free_energy)
    np.testing.assert_allclose(fit.counts.sum(), len(fit.labels))


def test_max_clusters_caps_the_search():
    rng = np.random.default_rng(7)
    x = np.vstack(
        [
            rng.normal(-6, 1, (300, 2)),
            rng.normal(6, 1, (300, 2)),
            rng.normal(0, 1, (300, 2)) + np.array([0.0, 12.0]),
        ]
    )
    assert libcluster_vdp(x).n_components == 3
    assert libcluster_vdp(x, max_clusters=2).n_components == 2
    assert libcluster_vdp(x, max_clusters=1).n_components == 1


def test_responsibilities_reproduce_the_labels():
    rng = np.random.default_rng(8)
    x = np.vstack([rng.normal(-3, 1, (400, 2)), rng.normal(3, 1, (600, 2))])
    fit = libcluster_vdp(x)
    resp = fit.responsibilities(x)
    assert resp.shape == (len(x), fit.n_components)
    np.testing.assert_allclose(resp.sum(axis=1), 1.0)
    np.testing.assert_array_equal(fit.predict(x), fit.labels)
    np.testing.assert_allclose(resp.sum(axis=0), fit.counts, rtol=1e-6)


def test_iteration_cap_warns():
    rng = np.random.default_rng(9)
    x = np.vstack([rng.normal(0, 1, (800, 2)), rng.normal(0, 4, (200, 2))])
    with pytest.warns(ConvergenceWarning, match="max_iter"):
        fit = libcluster_vdp(x, max_iter=2)
    assert not fit.converged


def test_principal_axis_matches_eigh():
    rng = np.random.default_rng(10)
    a = rng.normal(size=(4, 4))
    m = a @ a.T + np.eye(4)
    vec = principal_axis(m)
    ref = np.linalg.eigh(m)[1][:, -1]
    assert abs(abs(vec @ ref) - 1.0) < 1e-6
    np.testing.assert_array_equal(principal_axis(np.array([[2.0]])), [1.0])


def test_bad_input_and_parameters():
    with pytest.raises(InputError, match="finite"):
        libcluster_vdp(np.array([[0.0, np.nan]]))
    with pytest.raises(InputError, match="at least 1"):
        libcluster_vdp(np.zeros((0, 2)))
    with pytest.raises(ValueError, match="'nu0' should be greater than 1"):
        libcluster_vdp(np.zeros((5, 2)), nu0=0.5)
    with pytest.raises(ValueError, match="'alpha' should be greater than 0"):
        libcluster_vdp(np.zeros((5, 2)), alpha=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        libcluster_vdp(np.zeros((5, 2)) + 1.0)  # degenerate data must not warn


def test_quadratic_features_stay_accurate_far_from_the_centre():
    """The E-step's [1, x, vech(x x^T)] expansion against a direct Cholesky evaluation."""
    rng = np.random.default_rng(11)
    x = np.vstack(
        [rng.normal(0, 1, (500, 2)), rng.normal(0, 0.01, (100, 2)) + np.array([300.0, -200.0])]
    )
    fit = libcluster_vdp(x)
    assert fit.n_components == 2
    design = _vb.Design(x)
    scale_inv = fit.covariances * fit.dof[:, None, None]
    post = _vb.Posterior(
        counts=fit.counts, nu=fit.dof, beta=fit.mean_precision, means=fit.means - design.offset,
        iw=scale_inv, logdet_w=-np.linalg.slogdet(scale_inv)[1], kl_clusters=np.zeros(2),
        log_weights=fit.log_weights, kl_sticks=0.0,
        coef=_vb_kernels.coefficients(fit.dof, fit.mean_precision, fit.means - design.offset,
                                      scale_inv, *design.iu),
    )  # fmt: skip
    via_features = _vb.expected_loglike(design, post).T + fit.log_weights
    direct = fit._log_joint(x)
    own = (np.arange(len(x)), fit.labels)
    np.testing.assert_allclose(via_features[own], direct[own], rtol=0, atol=1e-6)
    np.testing.assert_allclose(via_features, direct, rtol=1e-9)


def test_the_defaults_have_one_home():
    """fit_vdp and fit_sklearn default to the documented settings (bcead.learn.settings)."""
    import inspect

    from bcead.learn import fit_sklearn
    from bcead.learn.settings import VDPSettings

    v = VDPSettings()
    shared = {"alpha", "beta0", "nu0", "w0_inv_scale", "prune", "n_components"}
    for func, names in ((fit_vdp, set(vars(v))), (fit_sklearn, shared)):  # sklearn: own tol
        for name, parameter in inspect.signature(func).parameters.items():
            if name in names:
                assert parameter.default == getattr(v, name), (func.__name__, name)


def test_warm_start_from_a_previous_fit_keeps_its_clusters():
    rng = np.random.default_rng(4)
    mu = [[0.0, 0.0], [8.0, 0.0], [0.0, 9.0]]
    x, _ = _mixture(rng, [0.5, 0.3, 0.2], mu, [np.eye(2)] * 3, 3000)
    cold = fit_vdp(x)
    assert cold.train_responsibilities.shape == (3, 3000)
    np.testing.assert_array_equal(cold.train_responsibilities.argmax(axis=0), cold.labels)
    moved = x + rng.normal(0.0, 0.05, x.shape)  # the next iteration's residuals
    warm = fit_vdp(moved, init=cold.train_responsibilities)
    assert warm.n_components == 3 and (warm.labels == cold.labels).mean() > 0.995
    assert warm.n_iter < fit_vdp(moved).n_iter  # no search from one cluster
    with pytest.raises(ValueError, match="'init'"):
        fit_vdp(x, init=np.ones((2, 10)))


def test_fit_on_rows_assigns_every_row_by_one_e_step():
    rng = np.random.default_rng(5)
    mu = [[0.0, 0.0], [8.0, 0.0], [0.0, 9.0]]
    x, truth = _mixture(rng, [0.5, 0.3, 0.2], mu, [np.eye(2)] * 3, 3000)
    rows = np.arange(0, 3000, 4)
    sub = fit_vdp(x, fit_rows=rows)
    alone = fit_vdp(x[rows])
    assert sub.labels.shape == (3000,) and sub.n_components == alone.n_components == 3
    np.testing.assert_allclose(sub.means, alone.means, rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(sub.labels[rows], alone.labels)
    np.testing.assert_array_equal(sub.labels, sub.predict(x))
    idx = _match(sub.means, mu)
    assert (idx[truth] == sub.labels).mean() > 0.995
    with pytest.raises(ValueError, match="'fit_rows'"):
        fit_vdp(x, fit_rows=[3000])


def test_normalise_columns_is_numpys_softmax_to_the_bit():
    from bcead.learn._vb_kernels import normalise_columns

    rng = np.random.default_rng(3)
    for k, n in ((1, 7), (4, 1300), (20, 2100)):
        # log-joints spread over exp's whole range, underflow and subnormal results included
        logq = np.concatenate([rng.uniform(-900, 40, (k, n // 2)),
                               rng.normal(0, 30, (k, n - n // 2))], axis=1)
        expected = logq.copy()
        top = expected.max(axis=0)
        expected -= top
        np.exp(expected, out=expected)
        norm = expected.sum(axis=0)
        expected /= norm
        got = logq.copy()
        got_top, got_norm = normalise_columns(got)
        assert np.array_equal(got, expected)
        assert np.array_equal(got_top, top) and np.array_equal(got_norm, norm)


def test_quadratic_features_are_the_design_rows():
    from bcead.learn._vb import Design

    x = np.random.default_rng(4).normal(size=(257, 4)) * [1.0, 30.0, 0.01, 5.0]
    design = Design(x)
    xc = x - x.mean(axis=0)
    iu = np.triu_indices(4)
    expected = np.vstack([np.ones((1, len(x))), xc.T, (xc[:, iu[0]] * xc[:, iu[1]]).T])
    assert np.array_equal(design.features_t, expected)
    assert design.features_t.flags["C_CONTIGUOUS"]


def test_vbem_leaves_the_callers_responsibilities_alone():
    from bcead.learn import _vb
    from bcead.learn._checks import make_prior

    rng = np.random.default_rng(5)
    x = np.vstack([rng.normal(-3, 1, (200, 2)), rng.normal(3, 1, (150, 2))])
    design = _vb.Design(x)
    prior = make_prior(2, alpha=1.0, beta0=1.0, nu0=None, w0_inv_scale=1.0, m0=0.0).shifted(
        design.offset)
    q0 = np.vstack([x[:, 0] < 0, x[:, 0] >= 0]).astype(float)
    kept = q0.copy()
    result = _vb.vbem(design, q0, prior, tol=1e-12, max_iter=50)
    assert np.array_equal(q0, kept) and result.n_iter > 3
    # the same passes by hand, each E-step into a new array
    q = kept
    for _ in range(result.n_iter):
        q, _ = _vb.e_step(design, _vb.m_step(design, q, prior))
    assert np.array_equal(q, result.q)
