"""Output sets: a command's files appear together or not at all, and a failed run leaves the
earlier results intact and marked stale, never mixed with new ones.

A command that writes a folder does, in order::

    outs = OutputSet(args.out, "optimise").begin()   # before any computation: checks the
                                                     # path, locks it, marks old results stale
    ...compute...
    write files into outs.tmp                        # a hidden sibling folder
    outs.commit()                                    # manifest, then one rename into place

``begin`` refuses (``InputError``, one line) an empty path, an existing file, a read-only
folder or parent, and a non-empty folder that is not an earlier fesmsk result (no manifest),
so nothing is computed for an output that cannot be written and no user folder is replaced.
``commit`` writes ``fesmsk-output.json`` (command, arguments, time, every file with its size
and SHA-256) last into the temporary folder and swaps it with the old one in one atomic
``renameat2(RENAME_EXCHANGE)`` (Linux; elsewhere two renames). Until then the old folder
carries ``STALE.json`` ("a later run started ... and has not finished"); ``abort`` (called by
``fesmsk.cli`` for any failure, Ctrl-C included) removes the temporary folder and records the
reason there. A SIGKILL leaves the marker and a ``.<name>.partial-<pid>-…`` folder, which the
next run removes. Readers call :func:`stale_reason`.
"""

from __future__ import annotations

import ctypes
import errno
import hashlib
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from fesmsk.errors import InputError
from fesmsk.io.atomic import json_text, write_json
from fesmsk.io.lock import FolderLock

MANIFEST_NAME = "fesmsk-output.json"
STALE_NAME = "STALE.json"
MANIFEST_FORMAT = "fesmsk-output"

_OPEN: list["OutputSet"] = []
#: input files and folders of the running command (:func:`declare_inputs`); no output may be,
#: lie inside or contain one of them
_INPUTS: list[Path] = []


def declare_inputs(*paths) -> None:
    """Record input paths of the running command (``fesmsk.cli`` clears them per command)."""
    for p in paths:
        if p is not None and str(p).strip() != "":
            _INPUTS.append(Path(os.path.abspath(p)))


def clear_inputs() -> None:
    _INPUTS.clear()


def _real(p: Path) -> Path:
    return Path(os.path.realpath(os.path.abspath(p)))


def _inside(a: Path, b: Path) -> bool:
    """``a`` is ``b`` or lies inside it (both resolved)."""
    return a == b or b in a.parents


def check_against_inputs(path, field: str, inputs=(), *, is_file: bool = False) -> None:
    """One rule for every command: an output is not an input, does not lie inside an input
    folder (a file may, if it replaces nothing the folder holds as data, e.g. ``view.html``
    beside a result) and does not contain an input (its replacement would delete it)."""
    out = _real(Path(path))
    for inp in [*map(Path, inputs), *_INPUTS]:
        src = _real(inp)
        if src == out:
            raise InputError(field, str(path), f"is the input {inp}: writing there would "
                             "replace it; choose a new folder outside the inputs")
        if _inside(src, out):
            raise InputError(field, str(path), f"contains the input {inp}: writing there would "
                             "replace the input; choose a folder outside it")
        if _inside(out, src) and out != src and src.is_dir():
            if not is_file:
                raise InputError(field, str(path), f"lies inside the input folder {inp}; "
                                 "choose a folder outside it")
            if out.exists():
                listed = (read_manifest(src) or {}).get("files", {})
                rel = str(out.relative_to(src))
                if rel in listed or rel in (MANIFEST_NAME, STALE_NAME) \
                        or not (src / MANIFEST_NAME).is_file():
                    raise InputError(field, str(path), f"would overwrite {rel} of the input "
                                     f"folder {inp}; choose another file")


def _refuse_system_folder(p: Path, field: str) -> None:
    r = _real(p)
    if r == Path(r.anchor) or r == _real(Path.home()):
        raise InputError(field, str(p), "is the file-system root or the home folder; choose a "
                         "sub-folder")


def _nearest_existing(path: Path) -> Path:
    p = path
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def _writable(path: Path) -> bool:
    """Write access by the permission bits *and* access(2) (root passes access(2) always);
    a folder needs search (x) permission too, a file does not (a writable data file without
    the x bit was called read-only)."""
    try:
        st = path.stat()
    except OSError:
        return False
    need = os.W_OK | (os.X_OK if path.is_dir() else 0)
    return bool(st.st_mode & 0o222) and os.access(path, need)


def check_parent(path: Path, field: str) -> None:
    """The folder that will hold ``path`` exists (or can be made) and is writable."""
    anc = _nearest_existing(path.parent)
    if not anc.is_dir():
        raise InputError(field, str(path), f"cannot be created: {anc} is a file, not a folder")
    if not _writable(anc):
        raise InputError(field, str(path), f"cannot be written: {anc} is read-only")


def check_output_file(path, field: str = "--out", inputs=()) -> Path:
    """A single output file: a non-empty path that is not a folder, in a writable folder, not
    an input (:func:`check_against_inputs`)."""
    if path is None or str(path).strip() == "":
        raise InputError(field, path, "must name a file (an empty path is not an output)")
    p = Path(path)
    check_against_inputs(p, field, inputs, is_file=True)
    if p.is_dir():
        raise InputError(field, str(p), "is a folder; give a file name")
    if p.exists() and not _writable(p):
        raise InputError(field, str(p), "exists and is read-only")
    check_parent(p, field)
    return p


def check_output_folder(path, field: str = "--out", require_manifest: bool = True,
                        inputs=()) -> Path:
    """An output folder: new, empty, or an earlier fesmsk result (``require_manifest``); never
    the root or home folder, an input, inside one or holding one."""
    if path is None or str(path).strip() == "":
        raise InputError(field, path, "must name a folder (an empty path would write into the "
                         "working directory)")
    p = Path(path)
    _refuse_system_folder(p, field)
    check_against_inputs(p, field, inputs)
    if p.exists() and not p.is_dir():
        raise InputError(field, str(p), "exists and is not a folder")
    if p.is_dir():
        if not _writable(p):
            raise InputError(field, str(p), "is a read-only folder")
        entries = [e for e in p.iterdir() if e.name != STALE_NAME]
        if require_manifest and entries and not (p / MANIFEST_NAME).is_file():
            raise InputError(field, str(p), "is a non-empty folder that holds no fesmsk result "
                             f"(no {MANIFEST_NAME}); choose a new or empty folder")
        if p.resolve() == Path.cwd().resolve() or p.resolve() == Path.home().resolve():
            raise InputError(field, str(p), "is the working or home folder; choose a sub-folder")
    check_parent(p, field)
    return p


def check_batch_folder(path, command: str, field: str = "--out", inputs=(),
                       own_files=("summary.csv",)) -> Path:
    """The output folder of a batch command (``identify``): new, empty, or holding only what
    that command writes there (``own_files``, sub-folders that are ``command``'s output sets,
    hidden lock and temporary files). Anything else (a data folder, ``/``) is refused before
    any file is created, so no sub-folder replacement can delete a user's files."""
    p = check_output_folder(path, field, require_manifest=False, inputs=inputs)
    if p.is_dir():
        for e in p.iterdir():
            if e.name.startswith(".") or e.name in (STALE_NAME, *own_files):
                continue
            m = read_manifest(e) if e.is_dir() else None
            if m is None or m.get("command") != command:
                raise InputError(field, str(p), f"holds {e.name}, which is not a `fesmsk "
                                 f"{command}` result; choose a new or empty folder")
    return p


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - another user's process
        return True
    return True


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap two paths (Linux renameat2 RENAME_EXCHANGE); False if unsupported."""
    if not sys.platform.startswith("linux"):
        return False  # pragma: no cover
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):  # pragma: no cover - old glibc
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    at_fdcwd, rename_exchange = -100, 2
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.EOPNOTSUPP):  # pragma: no cover
        return False
    raise OSError(err, os.strerror(err), str(a))  # pragma: no cover


def sha256_file(path: Path) -> str:
    """Hex SHA-256 of a file's bytes (read in 1 MiB chunks)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def read_manifest(folder) -> dict | None:
    """The manifest of an output folder, or None (absent or unreadable)."""
    import json  # noqa: PLC0415
    try:
        return json.loads((Path(folder) / MANIFEST_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def stale_reason(folder) -> str | None:
    """Why ``folder``'s results are stale (a later run failed or has not finished), or None."""
    import json  # noqa: PLC0415
    f = Path(folder) / STALE_NAME
    if not f.exists():
        return None
    try:
        return str(json.loads(f.read_text(encoding="utf-8")).get("reason", "marked stale"))
    except (OSError, ValueError):
        return "marked stale"


class OutputSet:
    """One command's output folder, written as a unit (see the module docstring)."""

    def __init__(self, path, command: str, *, field: str = "--out", lock: bool = True,
                 require_manifest: bool = True, argv=None, inputs=()):
        self.path = check_output_folder(path, field, require_manifest, inputs)
        self.command = command
        self.field = field
        self.argv = list(sys.argv[1:] if argv is None else argv)
        self._lock = FolderLock(self.path, command, field) if lock else None
        self.tmp: Path | None = None
        self._t0 = time.strftime("%Y-%m-%d %H:%M:%S")

    # -- lifecycle ---------------------------------------------------------------------
    def begin(self) -> "OutputSet":
        if self._lock is not None:
            self._lock.acquire()
        try:
            self._clean_debris()
            if self.path.is_dir() and any(self.path.iterdir()):
                self._mark_stale(f"a later `fesmsk {self.command}` run (pid {os.getpid()}, "
                                 f"started {self._t0}) is replacing these results and has not "
                                 "finished")
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.path.name}.partial-{os.getpid()}-",
                                             dir=self.path.parent))
        except BaseException:
            self._release()
            raise
        _OPEN.append(self)
        return self

    def commit(self) -> Path:
        """Write the manifest, then put the new folder in place of the old one."""
        files = sorted(p for p in self.tmp.rglob("*") if p.is_file())
        manifest = {"format": MANIFEST_FORMAT, "format_version": 1, "command": self.command,
                    "arguments": self.argv, "started": self._t0,
                    "finished": time.strftime("%Y-%m-%d %H:%M:%S"),
                    "files": {str(p.relative_to(self.tmp)): {"bytes": p.stat().st_size,
                                                             "sha256": sha256_file(p)}
                              for p in files}}
        write_json(self.tmp / MANIFEST_NAME, manifest)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(self.tmp, 0o777 & ~mask)
        if self.path.exists():
            if _exchange(self.tmp, self.path):
                shutil.rmtree(self.tmp, ignore_errors=True)   # now the old results
            else:  # pragma: no cover - non-Linux
                old = self.path.parent / f".{self.path.name}.old-{os.getpid()}"
                os.rename(self.path, old)
                os.rename(self.tmp, self.path)
                shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(self.tmp, self.path)
        self.tmp = None
        self._release()
        return self.path

    def abort(self, reason: str) -> None:
        """Drop the new files; keep the old ones, marked stale with ``reason``."""
        if self.tmp is not None:
            shutil.rmtree(self.tmp, ignore_errors=True)
            self.tmp = None
        if self.path.is_dir() and (self.path / STALE_NAME).exists():
            self._mark_stale(f"a later `fesmsk {self.command}` run (started {self._t0}) "
                             f"failed: {reason}; these files are from an earlier run")
        self._release()

    # -- helpers -----------------------------------------------------------------------
    def _release(self):
        if self in _OPEN:
            _OPEN.remove(self)
        if self._lock is not None:
            self._lock.release()

    def _mark_stale(self, reason: str) -> None:
        from fesmsk.io.atomic import atomic_write_text  # noqa: PLC0415
        atomic_write_text(self.path / STALE_NAME, json_text(
            {"stale": True, "reason": reason, "command": self.command, "pid": os.getpid(),
             "marked": time.strftime("%Y-%m-%d %H:%M:%S")}))

    def _clean_debris(self) -> None:
        """Remove temporary folders of runs that died (their pid is gone)."""
        parent = self.path.parent
        if not parent.is_dir():
            return
        for kind in ("partial", "old"):
            for p in parent.glob(f".{self.path.name}.{kind}-*"):
                try:
                    pid = int(p.name.rsplit(f".{kind}-", 1)[1].split("-")[0])
                except (IndexError, ValueError):
                    continue
                if _pid_alive(pid) and pid != os.getpid():
                    continue
                if kind == "old" and not self.path.exists():
                    os.rename(p, self.path)   # killed between the two fallback renames
                else:
                    shutil.rmtree(p, ignore_errors=True)

    def __enter__(self):
        return self.begin()

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.commit()
        else:
            self.abort(f"{exc_type.__name__}: {exc}")


def abort_open(reason: str) -> None:
    """Abort every output set begun and not committed (``fesmsk.cli`` on any failure)."""
    for s in list(_OPEN):
        s.abort(reason)
