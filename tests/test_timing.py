"""bcead.timing: stages add wall and CPU time to the active profile only."""

from __future__ import annotations

import time

from bcead.timing import recording, stage


def test_stages_sum_into_the_active_profile_and_nest():
    with recording() as outer:
        with stage("a"):
            time.sleep(0.01)
        with stage("a"), stage("b"):
            sum(range(20000))
        with recording() as inner, stage("c"):
            pass
    assert set(outer.wall) == {"a", "b"} and set(inner.wall) == {"c"}
    assert outer.wall["a"] >= 0.01 and outer.wall["a"] >= outer.wall["b"] >= 0.0
    assert outer.cpu["a"] >= outer.cpu["b"] >= 0.0
    assert outer.as_dict() == {"wall": outer.wall, "cpu": outer.cpu}


def test_without_a_profile_a_stage_only_runs_its_block():
    done = []
    with stage("x"):
        done.append(1)
    assert done == [1]
