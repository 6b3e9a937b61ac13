"""The one key factory of the gtsam graphs: epoch states, ambiguities, reference-test variables.

Ambiguity keys index the explicit arc table of :class:`bcead.core.layout.Layout` (never packed
arithmetic such as ``10000 * prn + arc``, which collides silently).
"""

from __future__ import annotations

import gtsam


def epoch_key(epoch: int) -> int:
    """Key of the whole state vector of one epoch (position, clock, tropo, ISBs)."""
    return gtsam.symbol("x", int(epoch))


def ambiguity_key(index: int) -> int:
    """Key of the float ambiguity of arc ``index`` (row of ``Layout.arc_ids``)."""
    return gtsam.symbol("a", int(index))


def constants_key() -> int:
    """Key of the motion model's constants over the recording (one vector: the odometry's gyro
    bias, odometer scale and lever arm)."""
    return gtsam.symbol("m", 0)


def position_key(epoch: int) -> int:
    """Key of the receiver position (Point3) in the gtsam built-in factor reference graph."""
    return gtsam.symbol("p", int(epoch))


def clock_key(epoch: int) -> int:
    """Key of the receiver clock (double, seconds) in the built-in factor reference graph."""
    return gtsam.symbol("c", int(epoch))
