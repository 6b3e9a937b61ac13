"""The compiled kernels never fail a run for want of a writable cache folder (issue 20.11).

``bcead estimate`` runs in a subprocess from a read-only copy of the package, for a user who
can write neither the package nor the home folder: numba's ``cache=True`` alone fails there
with ``cannot cache function ...: no locator available``. As root (who writes anywhere), the
subprocess drops the capabilities that override file permissions (``setpriv``).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from demo_files import run_demo

from bcead.cli import main

REPO = Path(__file__).resolve().parents[1]


def _unprivileged() -> list[str] | None:
    """Prefix of a command that runs without permission-overriding capabilities."""
    if os.geteuid() != 0:
        return []
    if shutil.which("setpriv") is None:
        return None
    probe = subprocess.run(["setpriv", "--bounding-set", "-dac_override,-dac_read_search",
                            "true"], capture_output=True)
    if probe.returncode != 0:
        return None
    return ["setpriv", "--bounding-set", "-dac_override,-dac_read_search,-fowner"]


@pytest.fixture(scope="module")
def readonly_install(tmp_path_factory):
    """A read-only copy of the package (no compiled cache), a read-only home, a demo table."""
    prefix = _unprivileged()
    if prefix is None:
        pytest.skip("running as root without setpriv: cannot make a folder root cannot write")
    root = tmp_path_factory.mktemp("readonly-install")
    shutil.copytree(REPO / "bcead", root / "site" / "bcead",
                    ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    (root / "home").mkdir()
    files = run_demo(root / "demo", seed=3)
    table = root / "demo" / "table.parquet"
    assert main(["observations", "--obs", str(files["out"]), "--nav", str(files["nav"]),
                 "--out", str(table)]) == 0
    for folder in (root / "site", root / "home"):
        for path in [folder, *folder.rglob("*")]:
            path.chmod(0o555 if path.is_dir() else 0o444)
    (root / "out").mkdir()
    yield prefix, root, table
    for path in [root, *root.rglob("*")]:
        path.chmod(0o755 if path.is_dir() else 0o644)


def _estimate(prefix, root: Path, table: Path, out: str, **env: str):
    environment = {k: v for k, v in os.environ.items()
                   if k not in ("NUMBA_CACHE_DIR", "BCEAD_CACHE", "XDG_CACHE_HOME")}
    environment.update(HOME=str(root / "home"), PYTHONPATH=str(root / "site"), **env)
    return subprocess.run([*prefix, sys.executable, "-m", "bcead.cli", "estimate", str(table),
                           "--estimator", "l2", "--out", str(root / "out" / out)],
                          capture_output=True, text=True, env=environment, cwd=root / "out")


@pytest.mark.slow
def test_estimate_runs_from_a_read_only_install_with_or_without_a_user_cache(readonly_install):
    prefix, root, table = readonly_install
    run = _estimate(prefix, root, table, "nocache.csv")        # nothing writable: no cache
    assert run.returncode == 0, run.stderr
    assert "no locator" not in run.stderr and "Traceback" not in run.stderr
    assert not list((root / "site").rglob("*.nbi"))
    cache = root / "out" / "user-cache"
    run = _estimate(prefix, root, table, "cached.csv", BCEAD_CACHE=str(cache))
    assert run.returncode == 0, run.stderr
    assert list((cache / "numba").rglob("*.nbi")), "nothing cached in $BCEAD_CACHE/numba"
    first = (root / "out" / "nocache.csv").read_text()
    assert first.startswith("week,tow,x,y,z") and (root / "out" / "cached.csv").read_text() == first
