# BCE-AD's K and score threshold by documented rules instead of the values that won on the
# synthetic problems (issue 18 item 6): K from the (log) eigengap of the graph Laplacian among
# the n_clusters + 1 smallest non-trivial eigenvalues (von Luxburg 2007, sec. 8.3), and a
# feature selected only if it also beats the control columns (random probes, Stoppiglia et
# al., JMLR 2003). Combine with bce_ad_residual_graph.yaml (both --overlay) for the residual
# graph.
bce_ad:
  mcfs:
    n_clusters_rule: eigengap
    selection: controls
