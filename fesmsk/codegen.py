"""Optional C code generation of CasADi Functions with an on-disk cache.

CasADi's virtual machine evaluates an SX Function at ~7 ns per instruction; the same
Function generated to C and compiled is 3–8× faster (benchmarks/predictive.py). Compiling
the large Jacobian/Hessian Functions of a transcription takes gcc 5–40 s, so the shared
library is cached on disk under a key of the generated source, the compiler flags and the
CasADi version: the first use of a (plant, method, interval) pays the compile, every later
process loads it in milliseconds.

Modes (the solver option ``codegen`` of a study spec, CLI ``--codegen``): ``off`` (the VM),
``on`` (compile now if not cached), ``cached`` (use a cached library if present, else the VM)
and ``auto``, the default: ``FESMSK_CODEGEN`` if that is set (the test suite sets ``off``),
else ``on`` when a C compiler is found (``CC``, default ``cc``) and ``off`` otherwise. The
summary of a solve records the mode used (:func:`codegen_mode` resolves ``auto``). A cold
cache pays the compile once per (plant, method, interval): 5-40 s (benchmarks/predictive.py).
Cache folder: ``FESMSK_CACHE_DIR``, else ``$XDG_CACHE_HOME/fesmsk/codegen``, else
``~/.cache/fesmsk/codegen``. Needs a C compiler (``CC``, default ``cc``).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import casadi as ca

from fesmsk.errors import InputError, SolverError

__all__ = ["MODES", "codegen_mode", "cache_dir", "compiled", "library_path", "load",
           "compile_library"]

MODES = ("off", "on", "cached", "auto")
FLAGS = ("-O1", "-shared", "-fPIC")


def codegen_mode(mode: str | None = None) -> str:
    """The mode to use, ``auto`` (or None) resolved: ``FESMSK_CODEGEN`` if set, else ``on``
    with a C compiler on the PATH, else ``off``. Returns off, on or cached."""
    m = "auto" if mode is None else mode
    if m not in MODES:
        raise InputError("codegen", m, f"one of {', '.join(MODES)}")
    if m == "auto":
        env = os.environ.get("FESMSK_CODEGEN")
        if env is not None:
            if env not in MODES:
                raise InputError("FESMSK_CODEGEN", env, f"one of {', '.join(MODES)}")
            if env != "auto":
                return env
        m = "on" if shutil.which(os.environ.get("CC", "cc")) else "off"
    return m


def cache_dir() -> Path:
    env = os.environ.get("FESMSK_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "fesmsk" / "codegen"


def library_path(key_text: str, tag: str) -> Path:
    """Cache path of the shared library for ``key_text`` (source or model fingerprint)."""
    cc = os.environ.get("CC", "cc")
    key = hashlib.sha256("\n".join([key_text, cc, *FLAGS, ca.__version__]).encode())
    return cache_dir() / f"{tag}_{key.hexdigest()[:24]}.so"


def load(functions_names, so: Path) -> dict:
    """Compiled Functions {key: name} of a cached library."""
    return {k: ca.external(name, str(so)) for k, name in functions_names.items()}


def compile_library(functions: dict, so: Path, tag: str = "fesmsk") -> Path:
    """Generate C for ``functions`` and compile it atomically into ``so``."""
    cc = os.environ.get("CC", "cc")
    if shutil.which(cc) is None:
        raise InputError("CC", cc, "C compiler not found (needed by FESMSK_CODEGEN=on)")
    cg = ca.CodeGenerator(f"{tag}.c", {"with_header": False})
    for f in functions.values():
        cg.add(f)
    so.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=so.parent) as tmp:
        c_file = Path(tmp) / f"{tag}.c"
        c_file.write_text(cg.dump(), encoding="utf-8")
        tmp_so = Path(tmp) / so.name
        r = subprocess.run([cc, *FLAGS, str(c_file), "-o", str(tmp_so), "-lm"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise SolverError(f"code generation: {cc} failed: {r.stderr[-2000:]}",
                              "compile error")
        os.replace(tmp_so, so)       # atomic: a concurrent run sees all or nothing
    return so


def compiled(functions: dict, mode: str | None = None, tag: str = "fesmsk") -> dict:
    """``functions`` ({key: Function}) as compiled Functions of one cached shared library,
    keyed by their generated source; unchanged in mode ``off`` (or ``cached`` on a miss)."""
    m = codegen_mode(mode)
    if m == "off":
        return functions
    cg = ca.CodeGenerator(f"{tag}.c", {"with_header": False})
    for f in functions.values():
        cg.add(f)
    so = library_path(cg.dump(), tag)
    if not so.exists():
        if m == "cached":
            return functions
        compile_library(functions, so, tag)
    return load({k: f.name() for k, f in functions.items()}, so)
