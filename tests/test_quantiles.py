"""bcead.quantiles.chi2_ppf against scipy.stats.chi2.ppf."""

import numpy as np
import pytest
from scipy.stats import chi2

from bcead.quantiles import chi2_ppf


def test_chi2_ppf_is_scipy_stats_to_the_bit():
    p = np.array([0.0, 1e-12, 0.01, 0.5, 0.9, 0.95, 0.99, 0.999, 1 - 1e-9, 1.0])
    for df in (1, 2, 3, 4.5, 7, 30, 200):
        assert np.array_equal(chi2_ppf(p, df), chi2.ppf(p, df))
    dof = np.array([1, 2, 5, 9, 14])
    assert np.array_equal(chi2_ppf(0.999, dof), chi2.ppf(0.999, dof))


@pytest.mark.parametrize(("p", "df"), [(-0.1, 3), (1.5, 3), (0.5, 0), (0.5, -2), (np.nan, 3)])
def test_chi2_ppf_outside_the_domain_is_nan_like_scipy(p, df):
    assert np.isnan(chi2_ppf(p, df)) and np.isnan(chi2.ppf(p, df))


def test_chi2_ppf_scalar_in_scalar_out():
    value = chi2_ppf(0.99, 3)
    assert isinstance(value, float) and value == chi2.ppf(0.99, 3)
