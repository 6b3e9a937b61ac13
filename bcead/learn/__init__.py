"""Unsupervised learning used by BCE and BCE-AD: variational DP-GMM clustering and MCFS.

- :func:`fit_vdp`: libcluster's variational Dirichlet-process Gaussian mixture (greedy splits).
- :func:`fit_sklearn`: the same model via scikit-learn's truncated ``BayesianGaussianMixture``.
- :func:`bcead.learn.mcfs.mcfs`: multi-cluster feature selection (Cai, Zhang & He, KDD 2010;
  import it from its module: ``bcead.learn.mcfs`` is the module).

All are pure functions of arrays returning frozen result objects (:class:`MixtureFit`,
:class:`FeatureSelection`); their defaults are documented in :mod:`bcead.learn.settings`. The
names below are imported on first use (scikit-learn loads only then).
"""

from __future__ import annotations

import importlib
from typing import Any

__all__ = ["FeatureSelection", "MixtureFit", "fit_sklearn", "fit_vdp"]

_HOMES = {"FeatureSelection": "mcfs", "MixtureFit": "mixture",
          "fit_sklearn": "mixture", "fit_vdp": "vdp"}


def __getattr__(name: str) -> Any:
    if name not in _HOMES:
        raise AttributeError(f"module 'bcead.learn' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"bcead.learn.{_HOMES[name]}"), name)
    globals()[name] = value
    return value
