"""bcead.learn._lars equals scikit-learn's LAR path (lars_path_gram, method 'lar')."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from sklearn.exceptions import ConvergenceWarning
from sklearn.linear_model import lars_path_gram

from bcead.learn._lars import lar_coefficients


def _problem(seed: int):
    rng = np.random.default_rng(seed)
    n, p = int(rng.integers(20, 300)), int(rng.integers(1, 9))
    x = rng.normal(size=(n, p)) * rng.uniform(0.1, 3.0, p)
    if seed % 5 == 0:
        x[:, 0] = 0.0  # a constant column (standardised to zeros)
    if seed % 7 == 0 and p > 2:
        x[:, 1] = 2.0 * x[:, 2]  # collinear columns: one is left out
    if seed % 3 == 0:
        x[:, -1] = 0.3 * x[:, 0] + 0.01 * rng.normal(size=n)
    x -= x.mean(axis=0)
    y = (seed % 2) * x @ rng.normal(size=p) + rng.normal(size=n)
    y = (y - y.mean()) / y.std()
    return x, y


@pytest.mark.parametrize("seed", range(60))
def test_lar_takes_scikit_learns_steps(seed):
    x, y = _problem(seed)
    gram, xy = x.T @ x, x.T @ y
    for steps in sorted({1, 2, 3, x.shape[1]}):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            _, _, path = lars_path_gram(xy, gram, n_samples=len(x), max_iter=steps,
                                        method="lar")
        ours = lar_coefficients(gram, xy, len(x), steps)
        np.testing.assert_allclose(ours, path[:, -1], rtol=1e-9,
                                   atol=1e-12 * np.abs(path).max(initial=1.0))


def test_no_correlation_left_gives_zeros():
    x = np.zeros((50, 3))
    y = np.random.default_rng(0).normal(size=50)
    np.testing.assert_array_equal(lar_coefficients(x.T @ x, x.T @ y, 50, 3), np.zeros(3))
