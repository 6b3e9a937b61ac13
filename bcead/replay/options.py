"""The ``replay:`` keys of a dataset: what a replay depends on besides its inputs, variant and
seed, as documented fields with no heavy import (the dataset specs read them without loading the
simulator; :class:`bcead.replay.scenario.ReplayOptions` adds the models' own sections).

Examples
--------
>>> ReplayKeys().fill_gaps_s, ReplayKeys(ionosphere="none").ionosphere
(0.0, 'none')
"""

from __future__ import annotations

from dataclasses import dataclass

from bcead.fields import Validated
from bcead.fields import field_ as _f

__all__ = ["FILL_GAPS_S", "IONOSPHERES", "PERSISTENT_CODE_BIAS_CORR_S", "ReplayKeys"]

FILL_GAPS_S = 0.0
"""Longest gap of the reference filled with receiver epochs, s (default 0: the gaps are kept)."""
PERSISTENT_CODE_BIAS_CORR_S = 1800.0
"""Default correlation time of the optional persistent code error, s (the drives' length)."""
IONOSPHERES = ("residual", "klobuchar", "none")
"""Choices of :attr:`ReplayKeys.ionosphere`."""


@dataclass(frozen=True)
class ReplayKeys(Validated):
    """Everything a replay depends on besides its inputs, variant and seed.

    The ``replay:`` keys of a dataset (:mod:`bcead.datasets`); :class:`bcead.replay.scenario.
    ReplayOptions` adds the variant and the models' sections (clock, environment, atmosphere,
    link budget), their modules' defaults.
    """

    mask_deg: float = _f(10.0, "elevation mask of the replayed receiver", "deg", low=0.0,
                         high=90.0)
    fill_gaps_s: float = _f(FILL_GAPS_S, "record receiver epochs through gaps of the reference "
                            "up to this long (0: the reference's epochs, its gaps kept)", "s",
                            "docs/replay.md", low=0.0)
    persistent_code_bias_m: float = _f(0.0, "standard deviation of an optional per-satellite "
                                       "persistent code error of the receiver (0: none)", "m",
                                       "docs/replay.md, 'Persistent code errors'", low=0.0)
    persistent_code_bias_corr_s: float = _f(PERSISTENT_CODE_BIAS_CORR_S, "its correlation time "
                                            "(first-order Gauss-Markov per satellite)", "s",
                                            "docs/replay.md", low=1e-9)
    ionosphere: str = _f("residual", "true ionospheric delay, + in the code and - in the phase: "
                         "'residual' (the broadcast Klobuchar delay times 1 + r, "
                         "bcead.replay.atmosphere_residual), 'klobuchar' (exactly the broadcast "
                         "model: no residual ionosphere) or 'none' (no ionospheric delay); the "
                         "other two are diagnostics, every random stream drawn as by default",
                         source="docs/bce-vs-l2.md", choices=IONOSPHERES)
    dual_frequency: bool = _f(False, "also record the L1 P(Y) code and the L2 code and phase "
                              "(RINEX P1 P2 L2) of a geodetic receiver: the ionosphere scaled by "
                              "(f1/f2)^2, the satellites' P1 / P2 biases, the L1 multipath, NLOS "
                              "and slips, their own thermal noise (bcead.replay.second_frequency);"
                              " for the ionosphere-free combination, table: {iono: iono_free}",
                              source="IS-GPS-200 20.3.3.3.3")
    signal_strength: str = _f("s1", "how the RINEX file carries the C/N0: 's1' an S1 "
                              "observation; 'ssi' only the signal-strength digit after each code "
                              "and phase, as many station files (the table's C/N0 is then "
                              "unknown unless table.cn0_from_ssi)", choices=("s1", "ssi"))
