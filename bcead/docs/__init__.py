"""The generated documentation, in one place: every generated part of a committed file.

- :mod:`bcead.docs.datasets`: the dataset schema (``$defs/dataset`` of the config schema) and the
  dataset section of ``config/README.md``, from :mod:`bcead.datasets`;
- :mod:`bcead.docs.readme`: the README's tables (estimator registry, results, benchmarks);
- :mod:`bcead.docs.real_data`: every result in docs/real_data.md (reusing the README's
  real-data tables);
- :mod:`bcead.docs.odometry`: docs/odometry.md's GNSS only against GNSS + odometry table and
  what its intervals resolve;
- :mod:`bcead.docs.generated`: the splice / ``--write`` / ``--check`` machinery they share.

``python -m bcead.docs --write`` regenerates all of them, ``--check`` exits 1 if one is stale.
"""
