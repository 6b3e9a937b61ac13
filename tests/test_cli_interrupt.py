"""Interrupted commands: Ctrl-C (SIGINT) exits 130 and SIGTERM 143, each with one line, and
no output of the command is left behind, half written or whole."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

from bcead.cli import INTERRUPTED, TERMINATED, Terminated, main
from bcead.data.embedded import embedded_path

PART1 = "smartloc-part1/Berlin_Potsdamer_Platz_part1_{}.txt.gz"


def _errors(path):
    rng = np.random.default_rng(0)
    pd.DataFrame({"week": 1, "tow": np.arange(50.0),
                  "horizontal": rng.random(50)}).to_parquet(path)


@pytest.mark.parametrize(("exception", "status", "word"), [
    (KeyboardInterrupt, INTERRUPTED, "interrupted"), (Terminated, TERMINATED, "terminated")])
def test_an_interruption_between_two_outputs_removes_the_first(tmp_path, monkeypatch, capsys,
                                                               exception, status, word):
    """The box plot writes its PNG and PDF, then is interrupted before its CSV."""
    from bcead.report import figures

    _errors(tmp_path / "l2.parquet")

    def interrupted(*args, **kwargs):
        assert (tmp_path / "box.png").is_file() and (tmp_path / "box.pdf").is_file()
        raise exception

    monkeypatch.setattr(figures, "data_csv", interrupted)
    code = main(["report", "boxplot", "--errors", f"l2={tmp_path / 'l2.parquet'}",
                 "--title", "t", "--out-stem", str(tmp_path / "box")])
    assert code == status
    assert sorted(p.name for p in tmp_path.iterdir()) == ["l2.parquet"]   # nothing else
    err = capsys.readouterr().err
    assert err == f"bcead: {word}; the command's outputs were removed\n"


def test_an_interruption_wrapped_by_python_is_still_an_interruption(tmp_path, monkeypatch,
                                                                     capsys):
    """Ctrl-C inside class creation (an import) reaches the CLI as a RuntimeError whose cause
    is the KeyboardInterrupt: still exit 130 and one line."""
    from bcead.report import figures

    _errors(tmp_path / "l2.parquet")

    def interrupted(*args, **kwargs):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise RuntimeError("Error calling __set_name__") from exc

    monkeypatch.setattr(figures, "data_csv", interrupted)
    code = main(["report", "boxplot", "--errors", f"l2={tmp_path / 'l2.parquet'}",
                 "--title", "t", "--out-stem", str(tmp_path / "box")])
    assert code == INTERRUPTED
    assert sorted(p.name for p in tmp_path.iterdir()) == ["l2.parquet"]
    assert capsys.readouterr().err == "bcead: interrupted; the command's outputs were removed\n"


@pytest.fixture(scope="module")
def part1_table(tmp_path_factory):
    path = tmp_path_factory.mktemp("interrupt") / "t.parquet"
    assert main(["observations", "--obs", str(embedded_path(PART1.format("Input"))),
                 "--format", "smartloc", "--out", str(path)]) == 0
    return path


@pytest.mark.parametrize(("sig", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_to_a_running_estimate(part1_table, tmp_path, sig, status):
    """A real BCE-AD run on the real part 1, signalled two seconds in."""
    out = tmp_path / "run"
    out.mkdir()
    proc = subprocess.Popen([sys.executable, "-m", "bcead.cli", "estimate", str(part1_table),
                             "--estimator", "bce-ad", "--out", str(out / "t.csv"),
                             "--diagnostics", str(out / "d.json"),
                             "--measurements", str(out / "m.parquet")],
                            stderr=subprocess.PIPE, text=True, cwd=tmp_path,
                            # as in a terminal, even when the tests run in the background
                            # (where SIGINT is ignored and children inherit that)
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(2.0)  # mid-fit: the whole run takes about 4 s on this machine class
    if proc.poll() is not None:
        pytest.skip("the run ended before the signal")
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    # a library's own handler (LLVM's, under numba) may end the process by re-raising the
    # signal once bcead has cleaned up: the shell then reports 128 + n as well
    assert proc.returncode in (status, -sig), err
    assert len(err.splitlines()) == 1 and err.startswith("bcead: "), err
    assert os.listdir(out) == []


@pytest.mark.parametrize(("sig", "status", "word"), [
    (signal.SIGINT, INTERRUPTED, "interrupted"), (signal.SIGTERM, TERMINATED, "terminated")])
@pytest.mark.parametrize("then", ["fails", "goes_on"])
def test_a_signal_swallowed_on_its_way_is_still_an_interruption(tmp_path, monkeypatch, capsys,
                                                                request, sig, status, word,
                                                                then):
    """A signal whose exception a C callback swallowed (numba compiling under llvmlite), after
    which the run fails with another error or goes on: still exit 128 + n, outputs removed."""
    from bcead.report import figures

    # Ctrl-C as in a terminal, even when the tests run in the background (SIGINT ignored)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    request.addfinalizer(lambda: signal.signal(signal.SIGINT, previous))

    _errors(tmp_path / "l2.parquet")
    real_csv = figures.data_csv

    def swallowing(*args, **kwargs):
        try:
            os.kill(os.getpid(), sig)
            time.sleep(1.0)   # the handler runs here
        except BaseException:   # what the callback does
            pass
        if then == "fails":
            raise RuntimeError("no compiled object yet")
        return real_csv(*args, **kwargs)

    monkeypatch.setattr(figures, "data_csv", swallowing)
    code = main(["report", "boxplot", "--errors", f"l2={tmp_path / 'l2.parquet'}",
                 "--title", "t", "--out-stem", str(tmp_path / "box")])
    assert code == status
    assert sorted(p.name for p in tmp_path.iterdir()) == ["l2.parquet"]
    assert capsys.readouterr().err == f"bcead: {word}; the command's outputs were removed\n"
