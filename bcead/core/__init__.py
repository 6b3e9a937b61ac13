"""The shared estimation core: one batch factor graph per collect.

``layout`` (variables and ordering) -> ``models`` (paper / standard linearisation; ``motion``:
the random walk or constant-velocity factors between epochs) -> ``noise``
(per-measurement covariances and kernels) -> ``assemble`` (fixed-pattern normal equations) ->
``solve`` (Gauss-Newton / LM over a CHOLMOD or gtsam backend) -> ``base`` (the robust loop every
estimator shares).
"""
