"""Public files of the authors' repositories that settings and docstrings cite (docs/sources.md).

Aliases: ``[BCE]`` wvu-navLab/Enabling-Robust-State-Estimation-through-Measurement-Error-
Covariance-Adaptation, ``[ICE]`` wvu-navLab/ICE, ``[DATA]`` wvu-navLab/GnssData, each at the
commit docs/sources.md gives; a path is relative to its repository's root.

Examples
--------
>>> BCE_TEST
'[BCE] examples/test_gnss_bce.cpp'
"""

__all__ = ["BCE_DCS", "BCE_FACTOR", "BCE_LM", "BCE_MAXMIX", "BCE_RNX", "BCE_RUN_ALL",
           "BCE_STATES", "BCE_STATS", "BCE_TEST", "BCE_VDP", "DATA_MAKE", "DATA_TRUTH",
           "ICE_MERGE", "ICE_RNX"]

_RG = "[BCE] 3rdparty/RobustGNSS/gtsam/gtsam"
"""The authors' modified gtsam inside [BCE]."""

BCE_RNX = "[BCE] examples/rnx_2_gtsam.cpp"
"""RINEX to .gtsam converter: preprocessing chain, slip detection, nominal point."""
BCE_TEST = "[BCE] examples/test_gnss_bce.cpp"
"""l2 and BCE: noise, priors, random walk, robust loop, stopping rule."""
BCE_DCS = "[BCE] examples/test_gnss_dcs.cpp"
"""DCS (--kernelWidth)."""
BCE_MAXMIX = "[BCE] examples/test_gnss_maxmix.cpp"
"""Max-mixtures (--mixWeight)."""
BCE_RUN_ALL = "[BCE] examples/run_all.sh"
"""The runs of the paper's tables (l2 = test_gnss_bce --robustIter 0)."""
BCE_STATS = "[BCE] examples/make_plots/utils/get_stats.m"
"""The error statistics of the paper's tables."""
BCE_STATES = f"{_RG}/gnssNavigation/nonBiasStates.h"
"""The 5-D epoch state."""
BCE_FACTOR = f"{_RG}/gnssNavigation/GNSSFactor.cpp"
"""The GNSS factor of the paper model."""
BCE_LM = f"{_RG}/nonlinear/LevenbergMarquardtParams.h"
"""Levenberg-Marquardt defaults of the authors' gtsam."""
BCE_VDP = "[BCE] 3rdparty/LibCluster/src/cluster.cpp"
"""libcluster's variational DP-GMM as BCE calls it."""
ICE_MERGE = "[ICE] 3rdparty/LibCluster/src/merge.cpp"
"""ICE's mixture merging (truncation level)."""
ICE_RNX = "[ICE] examples/rnx_2_gtsam.cpp"
"""The ICE copy of the converter."""
DATA_MAKE = "[DATA] bash/make_ds_1.sh"
"""The converter's arguments for the drives (--break_thresh, --break_window)."""
DATA_TRUTH = "[DATA] truth/drive_1.xyz"
"""An RTK truth file ('sow X Y Z')."""
