"""bench.stages: every robust iteration's stage profile, in wall and CPU time, and the ratios."""

from __future__ import annotations

from bcead.problems import outlier_problem
from bcead.settings import Settings
from bench.stages import run


def test_profile_of_bce_and_bce_ad_on_a_small_collect():
    table = outlier_problem(n_epochs=40, sats_per_system=8).table
    settings = Settings.from_mapping({"model": {"init": "table"}, "bce": {"max_iterations": 2}})
    out = run(table, settings, ["bce", "bce-ad"], repeat=1, ratio_to="bce")
    assert out["ratio_cpu"]["bce"] == 1.0 and out["ratio_wall"]["bce"] == 1.0
    ad, bce = out["estimators"]["bce-ad"], out["estimators"]["bce"]
    assert ad["robust_iterations"] == len(ad["iterations"]) - 1 >= 1
    assert {"setup", "solve"} <= set(ad["iterations"][0]["cpu"])
    robust = set(ad["iterations"][1]["cpu"])
    assert {"residuals", "scaling", "knn", "eigensolver", "lars", "vdp_search", "reweight",
            "solve"} <= robust
    assert not {"knn", "lars"} & set(bce["iterations"][1]["cpu"])
    for clock in ("wall", "cpu"):
        assert all(v >= 0.0 for v in ad["stage_total"][clock].values())
    assert sum(ad["stage_total"]["cpu"].values()) <= ad["total_cpu_s"] * 1.05 + 0.05
    assert out["ratio_cpu"]["bce-ad"] == ad["total_cpu_s"] / bce["total_cpu_s"]
