"""bcead: reproducible benchmark of robust GNSS state estimation (L2, DCS, MM, BCE, BCE-AD).

The command line has one sub-command per module of :mod:`bcead.commands`. Each module in
``bcead/commands/`` defines ``HELP`` (one line), ``add_arguments(parser)`` and
``run(args) -> int``. Bad input raises :class:`bcead.errors.InputError`; it is printed as ONE line
``bcead: error: <file>[:<line>]: <message>`` on stderr and the exit status is 2. The same holds for
bad arguments (no usage block), files that cannot be read and outputs that cannot be written (the
user's path is named, never a temporary file). A command's outputs are all written or none
(:func:`bcead.files.atomic.all_or_none`), also when it is interrupted: Ctrl-C (SIGINT) prints one
line and exits 130, SIGTERM (a scheduler's kill, Snakemake's cancel) 143, with every output of the
command removed and no temporary file left. Before anything loads numpy, the BLAS kernels and
threads that would make results depend on the CPU are pinned (:mod:`bcead.cpu`).

Examples
--------
    bcead --help
    bcead observations --obs drive.19O --nav brdc.18n --out table.parquet
    bcead estimate table.parquet --estimator bce-ad --out traj.csv --diagnostics diag.json
"""

from __future__ import annotations

import argparse
import importlib
import logging
import pkgutil
import signal
import sys
import threading
import warnings
from collections.abc import Sequence

from bcead import __version__
from bcead.errors import DataUnavailableError, InputError
from bcead.files.atomic import all_or_none

PROG = "bcead"
INTERRUPTED, TERMINATED = 130, 143
"""Exit statuses after SIGINT (Ctrl-C) and SIGTERM (128 + the signal number)."""


class Terminated(BaseException):
    """Raised by the SIGTERM handler, so that outputs are rolled back as on Ctrl-C."""


class ArgumentParser(argparse.ArgumentParser):
    """argparse with the CLI's error contract: one line ``bcead: error: ...``, exit status 2.

    Examples
    --------
    ``--format foo`` -> ``bcead: error: --format: invalid choice 'foo' (choose from ...); see
    'bcead observations --help'``
    """

    def error(self, message: str) -> None:  # type: ignore[override]
        message = " ".join(message.split()).removeprefix("argument ")
        message = message.replace("invalid choice: ", "invalid choice ")
        self.exit(2, f"{PROG}: error: {message}; see '{self.prog} --help'\n")


def _command_modules() -> list[str]:
    import bcead.commands as commands

    return sorted(m.name for m in pkgutil.iter_modules(commands.__path__) if not m.ispkg
                  and not m.name.startswith("_"))


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The argument parser with every sub-command registered (or just ``only``, when it names one:
    workflow jobs then import one command module, not all of them)."""
    names = _command_modules()
    if only is not None and only.replace("-", "_") in names:
        names = [only.replace("-", "_")]
    parser = ArgumentParser(prog=PROG, description=__doc__.split("\n")[0],
                            formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="more log output (repeat for debug)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in names:
        module = importlib.import_module(f"bcead.commands.{name}")
        cmd = sub.add_parser(name.replace("_", "-"), help=module.HELP, description=module.HELP)
        module.add_arguments(cmd)
        cmd.set_defaults(_run=module.run)
    return parser


def _fail(message: str) -> int:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    return 2


_received: list[int] = []
"""The signals received during :func:`main` (see :func:`_on_signal`)."""


def _on_signal(signum: int, frame: object) -> None:
    """SIGINT / SIGTERM: remembered, then raised (KeyboardInterrupt / :class:`Terminated`). An
    exception raised inside a C callback is swallowed there (numba's compiler under llvmlite:
    'Exception ignored on calling ctypes callback'), and the run then fails with another error
    or goes on: :func:`main` still reports the interruption."""
    _received.append(signum)
    raise Terminated if signum == signal.SIGTERM else KeyboardInterrupt


def _handle_signals() -> dict[int, object]:
    """Install :func:`_on_signal` for SIGTERM, and for SIGINT unless it is ignored (a job in
    the background); the previous handlers."""
    wanted = [signal.SIGTERM]
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        wanted.append(signal.SIGINT)
    return {s: signal.signal(s, _on_signal) for s in wanted}


def _received_interruption() -> BaseException | None:
    """The interruption of the last signal received during :func:`main` (None: none)."""
    if not _received:
        return None
    return Terminated() if _received[-1] == signal.SIGTERM else KeyboardInterrupt()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script (interruptions: one line, exit 130 / 143)."""
    if "numpy" not in sys.modules:  # OpenBLAS reads its variables when it loads
        from bcead.cpu import pin_environment

        pin_environment()
    _received.clear()
    main_thread = threading.current_thread() is threading.main_thread()
    previous = _handle_signals() if main_thread else {}
    try:
        return _main(argv)
    except (KeyboardInterrupt, Terminated) as exc:
        return _interrupted(exc)
    except Exception as exc:
        cause = _interruption(exc) or _received_interruption()
        if cause is None:
            raise
        return _interrupted(cause)
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _interruption(exc: BaseException) -> BaseException | None:
    """The Ctrl-C or SIGTERM behind ``exc``, if any: Python wraps an interruption raised inside
    some machinery (class creation during an import, ``__set_name__``) in another exception."""
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt | Terminated):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def _interrupted(exc: BaseException) -> int:
    word, status = ("terminated", TERMINATED) if isinstance(exc, Terminated) else \
        ("interrupted", INTERRUPTED)
    print(f"{PROG}: {word}; the command's outputs were removed", file=sys.stderr)
    return status


def _main(argv: Sequence[str] | None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    args = build_parser(command).parse_args(argv)
    level = (logging.WARNING, logging.INFO, logging.DEBUG)[min(args.verbose, 2)]
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    logging.captureWarnings(True)
    warnings.simplefilter("default")
    try:
        with all_or_none():
            status = int(args._run(args) or 0)
            swallowed = _received_interruption()   # swallowed on its way: still rolls back
            if swallowed is not None:
                raise swallowed
            return status
    except InputError as exc:
        return _fail(str(exc))
    except DataUnavailableError as exc:
        return _fail(" ".join(str(exc).split()))
    except OSError as exc:
        if exc.filename is None:
            raise
        return _fail(f"{exc.filename}: {_unreadable(exc)}")


def _unreadable(exc: OSError) -> str:
    """Why an input file could not be read, in words."""
    if isinstance(exc, FileNotFoundError):
        return "no such file"
    if isinstance(exc, IsADirectoryError):
        return "is a directory, expected a file"
    if isinstance(exc, PermissionError):
        return "cannot read this file (permission denied)"
    return f"cannot read this file ({(exc.strerror or str(exc)).lower()})"


if __name__ == "__main__":
    sys.exit(main())
