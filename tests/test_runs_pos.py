"""RTKLIB's .pos solution format of bcead.runs (issue 20.3): the fields RTKLIB writes, read
back as its readers read them (whitespace-separated values after the ``%`` header)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pymap3d

from bcead.runs import POS_QUALITY_SINGLE, pos_text, write_pos

GREENHOUSE = (856514.1467, -4843013.0689, 4047939.8237)   # the WVU nominal point, ECEF m


def _solution(n: int = 3, covariance: bool = True) -> pd.DataFrame:
    lat, lon, h = pymap3d.ecef2geodetic(*GREENHOUSE)
    frame = pd.DataFrame({"week": 2032, "tow": 500000.0 + 0.1 * np.arange(n),
                          "lat_deg": lat, "lon_deg": lon, "height_m": h + np.arange(n),
                          "ns": [7, 8, 9][:n]})
    if covariance:
        frame = frame.assign(cov_nn=0.04, cov_ee=0.09, cov_uu=0.25, cov_en=-0.01, cov_eu=0.02,
                             cov_nu=0.0)
    return frame


def test_the_fields_are_rtklibs():
    text = pos_text(_solution(), comments=("program   : bcead", "estimator : l2"))
    lines = text.splitlines()
    header = [ln for ln in lines if ln.startswith("%")]
    assert header[0] == "% program   : bcead" and "5:single" in header[2]
    assert header[-1].split()[1:] == ["GPST", "latitude(deg)", "longitude(deg)", "height(m)",
                                      "Q", "ns", "sdn(m)", "sde(m)", "sdu(m)", "sdne(m)",
                                      "sdeu(m)", "sdun(m)", "age(s)", "ratio"]
    rows = np.array([ln.split() for ln in lines if not ln.startswith("%")], dtype=float)
    assert rows.shape == (3, 15)
    lat, lon, h = pymap3d.ecef2geodetic(*GREENHOUSE)
    np.testing.assert_allclose(rows[:, :5], np.column_stack([
        np.full(3, 2032), 500000.0 + 0.1 * np.arange(3), np.full(3, lat), np.full(3, lon),
        h + np.arange(3)]), atol=5e-10)
    assert (rows[:, 5] == POS_QUALITY_SINGLE).all() and rows[:, 6].tolist() == [7, 8, 9]
    # sdn sde sdu, then sign(c) sqrt(|c|) of ne, eu, un (RTKLIB's sqvar), age, ratio
    np.testing.assert_allclose(rows[0, 7:], [0.2, 0.3, 0.5, -0.1, np.sqrt(0.02), 0.0, 0, 0],
                               atol=1e-4)


def test_the_data_lines_have_rtklibs_widths():
    line = next(ln for ln in pos_text(_solution(1)).splitlines() if not ln.startswith("%"))
    widths = [4, 10, 14, 14, 10, 3, 3, 8, 8, 8, 8, 8, 8, 6, 6]
    assert len(line) == sum(widths) + len(widths) - 1


def test_without_covariance_the_deviations_are_zero(tmp_path):
    write_pos(_solution(covariance=False), tmp_path / "run.pos")
    rows = [ln.split() for ln in (tmp_path / "run.pos").read_text().splitlines()
            if not ln.startswith("%")]
    assert all(float(v) == 0.0 for row in rows for v in row[7:])
