"""L2: least squares with the a-priori noise model, solved once ([BCE] examples/run_all.sh).

Examples
--------
>>> from bcead.estimators import make
>>> make("l2").name
'l2'
"""

from __future__ import annotations

from bcead.core.base import RobustEstimator


class L2(RobustEstimator):
    """Plain batch least squares: the base loop with no robust iteration."""

    name = "l2"
    family = "paper"
    description = "least squares with the a-priori noise model"
    source = "[BCE] examples/run_all.sh"
