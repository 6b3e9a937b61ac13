"""The demo target end to end, a new dataset added by configuration only, and incremental reruns.

One workflow run in a scratch working directory (a copy of config/ plus the tiny test overlay
config/test/config.yaml, which only cuts the robust iteration limit) builds the `demo` target and
a second demo with another seed that exists only in the copied configuration; the tests then
check the outputs, that a second run does nothing, that deleting one estimator's output reruns
only what depends on it, the figure/table determinism and the HTML report.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from bcead.estimators import ESTIMATORS

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SNAKEMAKE = str(BIN / "snakemake") if (BIN / "snakemake").exists() else "snakemake"
NEW = "demo_seed8"
DATASETS = ("demo_paper", "demo_standard", NEW)


def _snakemake(workdir: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}",
           "MPLBACKEND": "Agg"}
    return subprocess.run([SNAKEMAKE, *args, "-s", str(REPO / "Snakefile"), "--directory",
                           str(workdir), "--configfile", str(workdir / "config" / "config.yaml"),
                           str(workdir / "config" / "test" / "config.yaml")],
                          capture_output=True, text=True, env=env, cwd=workdir)


def _job_counts(output: str) -> dict[str, int]:
    if "Job stats:" not in output:
        return {}
    block = output.split("Job stats:", 1)[1].split("total", 1)[0]
    return {m[1]: int(m[2]) for m in re.finditer(r"^(\w[\w-]*)\s+(\d+)\s*$", block, re.M)}


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    """Run `demo` and the new dataset's target once; yield the working directory."""
    workdir = tmp_path_factory.mktemp("demo-workflow")
    shutil.copytree(REPO / "config", workdir / "config")
    path = workdir / "config" / "config.yaml"
    config = yaml.safe_load(path.read_text())
    config["datasets"][NEW] = {"kind": "demo", "simulation": NEW, "seed": 8,
                               "observations": "rinex", "mode": "standard"}
    config["targets"]["demo_new"] = [NEW]
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    run = _snakemake(workdir, "demo", "demo_new", "--cores", "2")
    assert run.returncode == 0, (run.stdout + run.stderr)[-6000:]
    return workdir


def _expected(dataset: str) -> list[str]:
    stems = ["stats", "stats_extra", "features", "faults"]
    figures = ["boxplot", "trace", "error_time", "error_cdf", "residuals", "features_grid",
               "partitions", "domains"]
    base = f"results/demo/{dataset}"
    return ([f"{base}/{s}_{dataset}.{e}" for s in stems for e in ("csv", "md", "tex")]
            + [f"{base}/{f}_{dataset}.{e}" for f in figures for e in ("png", "pdf", "csv")])


def test_every_output_of_every_dataset(demo_run):
    for dataset in DATASETS:
        for name in _expected(dataset):
            assert (demo_run / name).is_file(), name
    for stem in ("summary_demo", "summary_demo_new"):
        for ext in (".csv", ".md", ".tex", "_ci.csv", "_diff.csv", "/intervals.png",
                    "/intervals.csv", "/minima.csv"):
            assert (demo_run / "results" / f"{stem}{ext}").is_file()
    produced = [p for p in (demo_run / "results").rglob("*") if p.is_file()]
    assert all("demo" in str(p.relative_to(demo_run / "results")) for p in produced)


def test_tables_say_demo_and_hold_every_estimator(demo_run):
    md = (demo_run / f"results/demo/{NEW}/stats_{NEW}.md").read_text()
    assert md.startswith("# Demo: demo seed8")
    header = ",".join(["statistic", *ESTIMATORS])  # the demo targets run every estimator
    assert "| statistic | L2 | DCS | MM | BCE | BCE-AD | Huber |" in md
    csv = (demo_run / f"results/demo/{NEW}/stats_{NEW}.csv").read_text().splitlines()
    assert csv[0] == header and len(csv) == 4
    faults = (demo_run / f"results/demo/{NEW}/faults_{NEW}.csv").read_text().splitlines()
    assert faults[0] == header and faults[2].startswith("recall,0.000")
    # a different seed gives a different scenario
    other = (demo_run / "results/demo/demo_standard/stats_demo_standard.csv").read_text()
    assert other.splitlines()[1] != csv[1]


def test_every_job_logged_and_benchmarked(demo_run):
    for dataset in DATASETS:
        for est in ("l2", "dcs", "mm", "bce", "bce-ad"):
            assert (demo_run / f"logs/estimate/{dataset}/{est}.log").is_file()
            assert (demo_run / f"benchmarks/estimate/{dataset}/{est}.tsv").is_file()
    assert (demo_run / f"logs/simulate_demo/{NEW}.log").is_file()
    assert (demo_run / "logs/stats_table/demo/demo_paper.log").is_file()


def test_second_run_does_nothing_and_deleting_one_estimate_reruns_its_dependants(demo_run):
    again = _snakemake(demo_run, "-n", "demo", "demo_new")
    assert again.returncode == 0 and "Nothing to be done" in again.stdout + again.stderr
    (demo_run / "resources/estimates/demo_standard/dcs.csv").unlink()
    dry = _snakemake(demo_run, "-n", "demo", "demo_new", "--quiet", "rules")
    counts = _job_counts(dry.stdout + dry.stderr)
    assert counts == {"estimate": 1, "evaluate": 1, "stats_table": 1, "box_plot": 1,
                      "ground_trace": 1, "error_cdf": 1, "faults": 1, "bootstrap": 1,
                      "summary": 1, "demo": 1}
    rerun = _snakemake(demo_run, "demo", "--cores", "2")
    assert rerun.returncode == 0, (rerun.stdout + rerun.stderr)[-4000:]
    assert (demo_run / "resources/estimates/demo_standard/dcs.csv").is_file()


def test_tables_and_figure_data_are_regenerated_identically(demo_run):
    text = {p: p.read_bytes() for p in (demo_run / "results").rglob("*")
            if p.suffix in (".csv", ".md", ".tex")}
    rules = ["evaluate", "stats_table", "box_plot", "ground_trace", "error_time", "error_cdf",
             "residuals", "feature_table", "partitions", "domains", "faults", "bootstrap",
             "summary"]
    run = _snakemake(demo_run, "demo_new", "--cores", "2", "--forcerun", *rules)
    assert run.returncode == 0, (run.stdout + run.stderr)[-4000:]
    for path, before in text.items():
        assert path.read_bytes() == before, path


def test_html_report_with_captions(demo_run):
    run = _snakemake(demo_run, "demo_new", "--report", str(demo_run / "report.html"))
    assert run.returncode == 0, (run.stdout + run.stderr)[-4000:]
    html = (demo_run / "report.html").read_text(errors="replace")
    assert "boxplot_demo_seed8.png" in html and "Horizontal RSOS" in html
    for figure in ("error_time", "error_cdf", "residuals"):
        assert f"{figure}_demo_seed8.png" in html, figure
    assert "Cumulative distribution of the horizontal error" in html
