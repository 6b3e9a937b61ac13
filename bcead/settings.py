"""The one documented configuration of estimation: :class:`Settings` and its presets.

The public name of :mod:`bcead.estimators.settings`, which composes the core's sections
(:mod:`bcead.core.settings`), the defaults of :mod:`bcead.learn` (:mod:`bcead.learn.settings`)
and every estimator's section (:mod:`bcead.estimators.sections`) into one :class:`Settings`;
its keys are those of YAML settings files, ``--config`` and the configuration's ``settings``.
Each section class is importable from here as well.

Examples
--------
>>> Settings.from_mapping({"preset": "authors"}).model.mode
'paper'
"""

from bcead.core.settings import (
    DiagnosticsSettings,
    ModelSettings,
    MotionSettings,
    NoiseSettings,
    OdometrySettings,
    PriorSettings,
    RandomWalkSettings,
    SolverSettings,
)
from bcead.estimators.sections import (
    BCEADSettings,
    BCEADVDPSettings,
    BCESettings,
    CauchySettings,
    DCSSettings,
    GemanMcClureSettings,
    GNCSettings,
    HuberSettings,
    MaxMixtureSettings,
    RAIMSettings,
    SelfTuningSettings,
    TukeySettings,
    WelschSettings,
    WLSSettings,
)
from bcead.estimators.settings import (
    PRESETS,
    Settings,
    load_settings,
    settings_mapping,
    settings_table,
)
from bcead.learn.settings import MCFSSettings, VDPSettings

__all__ = [
    "PRESETS", "BCEADSettings", "BCEADVDPSettings", "BCESettings", "CauchySettings",
    "DCSSettings", "DiagnosticsSettings", "GNCSettings", "GemanMcClureSettings", "HuberSettings",
    "MCFSSettings", "MaxMixtureSettings", "ModelSettings", "MotionSettings", "NoiseSettings",
    "OdometrySettings", "PriorSettings", "RAIMSettings", "RandomWalkSettings",
    "SelfTuningSettings", "Settings", "SolverSettings", "TukeySettings", "VDPSettings",
    "WLSSettings", "WelschSettings", "load_settings", "settings_mapping", "settings_table",
]
