"""Run independent tasks locally on a process pool (default) or on a Dask cluster.

:class:`TaskRunner` maps a module-level function over argument tuples and returns the
results in order: ``workers=0`` runs in this process, ``workers=N`` on a
``concurrent.futures.ProcessPoolExecutor``, ``scheduler="tcp://HOST:PORT"`` (or ``tls://``)
on a Dask distributed cluster (``pip install "fesmsk[cluster]"``). The pool is created once
and reused across calls (a GA generation after another), so each worker compiles its plant
once. A task that raises makes :meth:`TaskRunner.map` raise with the task's index.

Lifecycle and security (issue 10): pool workers ignore SIGINT and die with this process
(:func:`fesmsk.lifecycle.pool_worker_init`), so a killed command leaves no worker finishing
its queue. :func:`check_scheduler` validates a scheduler address: a ``tls://`` one needs TLS
files (``tls={"ca", "cert", "key"}``) or ``distributed.comm.tls`` settings in a Dask config,
and a ``tcp://`` scheduler that is not on loopback gets a warning (anyone who can reach it can
run code on its workers; docs/identification.md, "Clusters"). :func:`dask_client` connects
with a ``distributed.security.Security`` object when the files are given.
"""

from __future__ import annotations

import ipaddress
import os
import sys
from pathlib import Path
from urllib.parse import urlsplit

from fesmsk.errors import InputError

__all__ = ["TaskRunner", "check_scheduler", "dask_client"]


class TaskRunner:
    """Context manager: ``with TaskRunner(workers, scheduler) as run: run.map(fn, args)``."""

    def __init__(self, workers: int | None = None, scheduler: str | None = None,
                 tls: dict | None = None):
        if workers is not None and scheduler is not None:
            raise InputError("workers", workers, "give either --workers or --scheduler, not both")
        if scheduler is not None:
            for line in check_scheduler(scheduler, tls):   # InputError for a bad address/TLS
                print(line, file=sys.stderr)
        w = (os.cpu_count() or 1) if workers is None else int(workers)
        if w < 0:
            raise InputError("workers", workers, "must be >= 0 (0 = run in this process)")
        self.workers, self.scheduler, self.tls = w, scheduler, tls
        self._pool = self._client = None

    @property
    def n_parallel(self) -> int:
        if self._client is not None:
            return max(1, len(self._client.scheduler_info().get("workers", {})))
        return max(1, self.workers)

    def __enter__(self):
        if self.scheduler is not None:
            self._client = dask_client(self.scheduler, self.tls)
        elif self.workers > 0:
            self._pool = _started_pool(self.workers)
        return self

    def __exit__(self, exc_type, exc, tb):
        if self._pool is not None:
            if exc_type is not None and not issubclass(exc_type, Exception):
                _kill_pool(self._pool)   # Ctrl-C / SIGTERM: stop now, do not finish the queue
            else:
                self._pool.shutdown(wait=True, cancel_futures=True)
        if self._client is not None:
            self._client.close()
        self._pool = self._client = None
        return False

    def submit(self, fn, *args):
        """One task as a future (``.result()``, ``.done()``): on the pool, the cluster, or run
        now in this process (workers = 0; its exception is kept in the future)."""
        if self._client is not None:
            return self._client.submit(fn, *args, pure=False)
        if self._pool is not None:
            return self._pool.submit(fn, *args)
        from concurrent.futures import Future  # noqa: PLC0415
        f = Future()
        try:
            f.set_result(fn(*args))
        except Exception as exc:  # noqa: BLE001 - delivered by .result(), as on a pool
            f.set_exception(exc)
        return f

    def wait_any(self, futures) -> tuple[set, set]:
        """(done, not done) once at least one of ``futures`` has finished."""
        futures = list(futures)
        if self._client is not None:
            from distributed import wait  # noqa: PLC0415
            r = wait(futures, return_when="FIRST_COMPLETED")
        else:
            from concurrent.futures import FIRST_COMPLETED, wait  # noqa: PLC0415
            r = wait(futures, return_when=FIRST_COMPLETED)
        return set(r.done), set(r.not_done)

    def map(self, fn, arg_tuples, on_done=None) -> list:
        """[fn(*a) for a in arg_tuples], in order; ``on_done()`` after each finished task."""
        tasks = list(arg_tuples)
        out = [None] * len(tasks)
        if self._client is not None:
            from distributed import as_completed  # noqa: PLC0415
            futs = {self._client.submit(fn, *a, pure=False): i for i, a in enumerate(tasks)}
            done = as_completed(futs)
        elif self._pool is not None:
            from concurrent.futures import as_completed  # noqa: PLC0415
            futs = {self._pool.submit(fn, *a): i for i, a in enumerate(tasks)}
            done = as_completed(futs)
        else:
            for i, a in enumerate(tasks):
                out[i] = fn(*a)
                if on_done:
                    on_done()
            return out
        for f in done:
            i = futs[f]
            try:
                out[i] = f.result()
            except Exception as exc:  # noqa: BLE001 - reported with the task's index
                raise RuntimeError(f"task {i} failed: {type(exc).__name__}: {exc}") from exc
            if on_done:
                on_done()
        return out


def _started_pool(workers: int):
    """A process pool whose workers exist, with SIGINT blocked, before this returns.

    The workers are forked (all at once: the fork start method launches every worker at the
    first submit) while this process blocks SIGINT, so that a Ctrl-C sent to the process group
    while a worker is still starting cannot kill it before its initializer ignores SIGINT (a
    worker dead in its start-up broke the pool and left ``fesmsk tune`` hanging at 0 % CPU).
    A Ctrl-C that arrives meanwhile stays pending and is raised here once the pool is up; the
    pool is then stopped before it propagates."""
    import signal  # noqa: PLC0415
    from concurrent.futures import ProcessPoolExecutor  # noqa: PLC0415

    from fesmsk.lifecycle import pool_worker_init  # noqa: PLC0415
    mask = hasattr(signal, "pthread_sigmask")
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT}) if mask else None
    pool = None
    try:
        try:
            pool = ProcessPoolExecutor(max_workers=workers, initializer=pool_worker_init,
                                       initargs=(os.getpid(),))
            pool.submit(os.getpid).result()      # forks the workers now
        finally:
            if mask:                             # a pending Ctrl-C is raised here, or one
                signal.pthread_sigmask(signal.SIG_SETMASK, old)   # another thread took above
    except BaseException:
        if pool is not None:                     # __exit__ never runs for a failed __enter__
            _kill_pool(pool)
        raise
    return pool


def _kill_pool(pool) -> None:
    """Terminate a pool's workers and drop its queue (an interrupt ends within seconds)."""
    procs = list(getattr(pool, "_processes", {}).values())
    for p in procs:
        try:
            p.terminate()
        except (OSError, AttributeError):  # pragma: no cover - already gone
            pass
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        p.join(timeout=2.0)


# ----------------------------------------------------------------------------------- Dask

def _is_loopback(host: str) -> bool:
    if host in ("localhost", "ip6-localhost"):
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def check_scheduler(address: str, tls: dict | None = None) -> list[str]:
    """Validate a scheduler address and its TLS files; return warnings (one line each)."""
    import importlib.util  # noqa: PLC0415
    if importlib.util.find_spec("distributed") is None:
        raise InputError("--scheduler", address, 'needs Dask: pip install "fesmsk[cluster]"')
    tls = {k: v for k, v in (tls or {}).items() if v}
    if not str(address).startswith(("tcp://", "tls://", "inproc://")):
        raise InputError("--scheduler", address, "must be an address like tcp://HOST:PORT or "
                         "tls://HOST:PORT")
    for k, v in tls.items():
        if not Path(v).is_file():
            raise InputError(f"--scheduler-tls-{k}", v, "no such file")
    scheme = address.split("://", 1)[0]
    if tls and scheme != "tls":
        raise InputError("--scheduler", address, "TLS files need a tls:// address")
    if scheme == "tls":
        if tls and set(tls) != {"ca", "cert", "key"}:
            raise InputError("--scheduler-tls-ca/--cert/--key", sorted(tls),
                             "give all three (CA, client certificate, client key)")
        if not tls and not _dask_tls_configured():
            raise InputError("--scheduler", address, "a tls:// scheduler needs "
                             "--scheduler-tls-ca/--cert/--key or distributed.comm.tls settings "
                             "in a Dask config file")
        return []
    host = urlsplit(address).hostname or ""
    if scheme == "tcp" and not _is_loopback(host):
        return [f"warning: scheduler {address} is neither on loopback nor TLS: anyone who can "
                "reach it can run code on its workers; use tls:// (docs/identification.md, "
                "Clusters)"]
    return []


def _dask_tls_configured() -> bool:
    try:
        import dask  # noqa: PLC0415
    except ImportError:  # pragma: no cover
        return False
    return bool(dask.config.get("distributed.comm.tls.ca-file", None)
                and dask.config.get("distributed.comm.tls.client.cert", None))


def dask_client(address: str, tls: dict | None = None):
    """A connected ``distributed.Client`` (TLS security object when files are given)."""
    try:
        from distributed import Client  # noqa: PLC0415
    except ImportError:  # pragma: no cover - depends on the installation
        raise InputError("--scheduler", address, 'needs Dask: pip install "fesmsk[cluster]"') \
            from None
    tls = {k: v for k, v in (tls or {}).items() if v}
    kw = {}
    if tls:
        from distributed.security import Security  # noqa: PLC0415
        kw["security"] = Security(tls_ca_file=tls["ca"], tls_client_cert=tls["cert"],
                                  tls_client_key=tls["key"], require_encryption=True)
    try:
        return Client(address, timeout="30s", **kw)
    except (OSError, TimeoutError) as exc:
        raise InputError("--scheduler", address, f"cannot be reached ({exc})") from None
    except (MemoryError, ValueError, TypeError) as exc:   # something answered, not Dask
        raise InputError("--scheduler", address, "answered, but not as a Dask scheduler "
                         f"({type(exc).__name__})") from None
