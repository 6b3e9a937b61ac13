"""A toy estimator registered from outside the package (tests/test_estimators_registration.py).

Importing this module is all it takes: one :func:`bcead.estimators.names.register` call gives the
registry its name, family, class and settings section. It is l2 whose down-weight flag compares
the final code variance with ``toy.reference_scale`` times the a-priori one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bcead.core.base import RobustEstimator
from bcead.core.problem import Problem
from bcead.estimators.names import register
from bcead.fields import Validated
from bcead.fields import field_ as _f


@dataclass(frozen=True)
class ToySettings(Validated):
    """The toy's own section."""

    reference_scale: float = _f(1.0, "scale of the a-priori code variance the down-weight flag "
                                "compares with", low=1e-12, source="tests/toy_estimator.py")


class Toy(RobustEstimator):
    """l2 with a scaled down-weight reference (settings ``toy``)."""

    name = "toy"
    family = "extended"
    description = "test only: l2 with a scaled down-weight reference"
    source = "tests"

    def _reference_variance(self, problem: Problem) -> np.ndarray:
        return self.settings_.toy.reference_scale * problem.apriori.cov[:, 0, 0]


register("toy", "extended", Toy, section="toy", settings=ToySettings)
