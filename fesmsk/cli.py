"""The ``fesmsk`` command line: discovers sub-commands in ``fesmsk._commands``.

Each module in ``fesmsk/_commands/`` defines ``register(subparsers)``, which adds its
sub-command(s) and sets ``func`` on the parser. Command modules import heavy libraries
(Pinocchio, CasADi) inside their run functions so that ``fesmsk --help`` stays fast.
Every expected failure ends in one line on stderr and an exit status, never a traceback:

* a bad argument (argparse, or a :class:`fesmsk.errors.FesmskError` raised later, e.g. an
  ``InputError`` naming the field and its allowed range, a failed solve): ``error: ...``, 2;
* an operating-system error (a file that cannot be read or written, a full disk): ``error:``
  with the file and the system's reason, 2; running out of memory: 2;
* Ctrl-C: ``interrupted``, 130; SIGTERM / SIGHUP: ``terminated``, 128 + the signal number.

In every case output sets begun by the command (:mod:`fesmsk.io.outset`) are aborted: the
new files are dropped and earlier results are kept, marked stale. Anything else is a bug and
propagates with its traceback (after the same clean-up).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import signal
import sys
import threading

import fesmsk
from fesmsk.errors import FesmskError


class OneLineParser(argparse.ArgumentParser):
    """argparse, with a usage error printed as one line (and exit status 2)."""

    def error(self, message):
        self.exit(2, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


class Terminated(BaseException):
    """SIGTERM or SIGHUP received (raised in the main thread by :func:`main`'s handler)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _terminate(signum, _frame):
    raise Terminated(signum)


def _os_message(exc: OSError) -> str:
    names = " -> ".join(str(f) for f in (exc.filename, exc.filename2) if f is not None)
    return f"{names}: {exc.strerror or exc}" if names else str(exc.strerror or exc)


def _cleanup(reason: str) -> None:
    """Abort the open output sets with further Ctrl-C / SIGTERM held off: a second signal
    (a double Ctrl-C, a wrapper forwarding the group's signal) must not interrupt the clean-up
    and print a traceback."""
    from fesmsk.io.outset import abort_open
    held = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM, getattr(signal, "SIGHUP", None)):
            if sig is not None:
                held[sig] = signal.signal(sig, signal.SIG_IGN)
    try:
        abort_open(reason)
    finally:
        for sig, h in held.items():
            signal.signal(sig, h)


def _interrupted_status() -> int:
    """130, the status of a handled Ctrl-C, made to stick.

    A KeyboardInterrupt that escapes code run through ``PyRun_String`` (Boost.Python's
    ``exec``, which Pinocchio's import runs) sets CPython's "unhandled KeyboardInterrupt"
    flag even when fesmsk catches it later; ``python -m fesmsk.cli`` then ends by SIGINT
    (status -2) instead of 130 (seen as a flaky interrupt test under load). The flag is
    cleared at the start of every ``PyRun_String``: one no-op evaluation resets it."""
    try:
        import ctypes
        run = ctypes.pythonapi.PyRun_String
        run.restype = ctypes.py_object
        run.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.py_object, ctypes.py_object]
        run(b"None", 258, {}, {})      # 258: Py_eval_input
    except (AttributeError, OSError, ValueError):  # pragma: no cover - not CPython
        pass
    return 130


def _check_out_early(args) -> None:
    """Before any work: ``--out`` / ``--html`` is not a declared input and does not contain
    one (:func:`fesmsk.io.outset.check_against_inputs`; the output set checks the rest)."""
    from fesmsk.io.outset import check_against_inputs
    for flag in ("out", "html"):
        value = getattr(args, flag, None)
        if isinstance(value, str) and value.strip():
            check_against_inputs(value, f"--{flag}", is_file=True)


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="fesmsk",
        description="Musculoskeletal models, identification and optimal control for FES "
                    "cycling and rowing (Pinocchio + CasADi).")
    parser.add_argument("--version", action="version", version=f"fesmsk {fesmsk.__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    from fesmsk import _commands
    for info in sorted(pkgutil.iter_modules(_commands.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"fesmsk._commands.{info.name}")
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    try:
        from fesmsk.io.outset import clear_inputs   # imports numpy: a Ctrl-C may land here
        clear_inputs()          # inputs are declared while the arguments are parsed
        parser = build_parser()     # imports every command module: a Ctrl-C may land here
        args = parser.parse_args(argv)
    except SystemExit as exc:       # a usage error (2), or --help / --version (0)
        return int(exc.code or 0)
    except KeyboardInterrupt:       # nothing begun yet: nothing to clean up
        print("interrupted", file=sys.stderr)
        return _interrupted_status()
    saved = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
            if sig is not None and signal.getsignal(sig) in (signal.SIG_DFL, None):
                saved[sig] = signal.signal(sig, _terminate)
    try:
        _check_out_early(args)
        rc = args.func(args)
    except FesmskError as exc:
        _cleanup(str(exc))
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        _cleanup("interrupted (Ctrl-C)")
        print("interrupted", file=sys.stderr)
        return _interrupted_status()
    except Terminated as exc:
        _cleanup(f"terminated by signal {signal.Signals(exc.signum).name}")
        print(f"terminated ({signal.Signals(exc.signum).name})", file=sys.stderr)
        return 128 + exc.signum
    except OSError as exc:
        _cleanup(_os_message(exc))
        print(f"error: {_os_message(exc)}", file=sys.stderr)
        return 2
    except MemoryError:
        _cleanup("out of memory")
        print("error: out of memory (reduce the problem size)", file=sys.stderr)
        return 2
    except BaseException as exc:
        _cleanup(f"internal error {type(exc).__name__}")
        raise
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)
    return int(rc or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
