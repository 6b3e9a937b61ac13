# BCE-AD with MCFS's graph built from the residual features alone (issue 18 item 6): the
# metadata are scored by how well they explain the residuals' structure, not by how they split
# the satellite tracks. Settings overlay (bcead.settings keys), merged over a dataset's:
#   bcead estimate TABLE --estimator bce-ad --spec resources/specs/<dataset>.yaml \
#       --overlay config/settings/bce_ad_residual_graph.yaml --out ... --diagnostics ...
bce_ad:
  mcfs:
    graph: residuals
