"""Comparison of an estimated trajectory with its reference: ENU, time matching, horizontal RSOS.

The error metric of the paper ([BCE] examples/make_plots/utils/get_stats.m): both trajectories are
rotated into a local East-North-Up frame about the FIRST reference point (WGS-84), estimate and
reference epochs are paired when their times differ by less than a tolerance (10 ms; every such
pair is kept, no interpolation), and the horizontal root-sum-of-squares error ``sqrt(dE^2 + dN^2)``
of each pair is summarised by its median, sample variance (N - 1) and maximum, plus mean, RMSE,
95th percentile.

- :mod:`bcead.evaluate.enu`        ECEF -> ENU about an origin (pymap3d)
- :mod:`bcead.evaluate.match`      every pair of epochs within a time tolerance
- (the trajectory CSV itself is a run file: :func:`bcead.runs.read_trajectory`)
- :mod:`bcead.evaluate.rsos`       per-epoch errors of one run
- :mod:`bcead.evaluate.stats`      the per-run statistics
"""
