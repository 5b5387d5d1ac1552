"""Batch identification of many subjects: local process pool by default, Dask for clusters.

One task per subject folder (:func:`identify_one`). Its result folder ``OUT/<subject>/`` is
an output set (:mod:`fesmsk.io.outset`), written as a unit: ``params.json`` + ``fit.png``,
or, if the subject fails (bad data, IPOPT failure, anything else), ``error.json`` and *no*
parameter file. ``params.json`` records the provenance key of its inputs and options
(:mod:`.provenance`) and the quality verdict (:mod:`.quality`: ``ok`` or ``poor-fit`` with the
reasons). A subject is skipped only if its folder holds a params.json with the same key and
no STALE.json (``force`` redoes it anyway).

:func:`run_batch` holds the output folder's lock for the whole run (a second run on the same
folder is refused with the owner's pid), runs the tasks through :mod:`.executors` (this
process, a process pool whose workers die with it, or Dask), shows a tqdm bar, and writes
``OUT/summary.csv`` atomically: one row per subject folder in OUT, this run's and earlier
ones (column ``run``), with ``status`` ok | poor-fit | failed | interrupted and the reason.
"""

from __future__ import annotations

import json
import os
import sys
import time
import traceback
from pathlib import Path

from fesmsk.errors import FesmskError, InputError
from fesmsk.io.atomic import write_csv, write_json
from fesmsk.io.isometric import find_subjects


class BatchRows(list):
    """The summary rows of this run's subjects; ``interrupted_by`` is the signal that stopped
    the run (None if it ran to the end)."""

    interrupted_by: int | None = None


def _load_json(path: Path):
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _subject_set(dest: Path, src: Path | None = None):
    """``OUT/<subject>/`` as an output set: new, empty or an earlier identify result (a folder
    of other files is refused, never replaced), and not the subject's data folder."""
    from fesmsk.io.outset import OutputSet  # noqa: PLC0415
    return OutputSet(dest, "identify", lock=False, inputs=[src] if src is not None else ()
                     ).begin()


def _failure_set(dest: Path, exc: BaseException, msg: str, tb: str | None, outs=None) -> None:
    """Replace ``dest`` by a set holding only ``error.json`` (no params.json: a failed re-run
    must not leave the parameters of other data or options looking valid)."""
    if outs is None:
        outs = _subject_set(dest)
    for p in outs.tmp.iterdir():
        p.unlink()
    write_json(outs.tmp / "error.json", {
        "subject": dest.name, "error": msg, "type": type(exc).__name__,
        "solver_status": getattr(exc, "status", None), "traceback": tb})
    outs.commit()


def identify_one(subject_dir: str, out_dir: str, force: bool = False, plot: bool = True,
                 config: dict | None = None) -> dict:
    """Identify one subject folder into ``out_dir/<folder name>/``; return its summary row.

    ``config``: keyword overrides of :class:`~.steps.IdentificationConfig` (plain values, so
    the task pickles to any worker).
    """
    from fesmsk.ocp.identification import report  # noqa: PLC0415
    from fesmsk.ocp.identification.provenance import is_current, provenance  # noqa: PLC0415

    src = Path(subject_dir)
    name = src.name
    dest = Path(out_dir) / name
    t0 = time.perf_counter()
    try:
        prov = provenance(src, config)
    except Exception as exc:  # noqa: BLE001 - unreadable inputs or bad options: this subject fails
        msg = f"{type(exc).__name__}: {exc}"
        _failure_set(dest, exc, msg, traceback.format_exc())
        return report.summary_row(name, None, "failed", msg, run="identified")
    if not force:
        params = is_current(dest, prov["key_sha256"])
        if params is not None:
            return report.summary_row(name, params, run="skipped (unchanged)")
    outs = _subject_set(dest, src)
    try:
        from fesmsk.io.isometric import load_subject  # noqa: PLC0415
        from fesmsk.ocp.identification.quality import assess_subject  # noqa: PLC0415
        from fesmsk.ocp.identification.steps import (IdentificationConfig,  # noqa: PLC0415
                                                     identify_subject)

        data = load_subject(src)
        results = identify_subject(data, IdentificationConfig(**(config or {})))
        elapsed = time.perf_counter() - t0
        params = report.params_dict(data.meta.subject_id, results, str(src), elapsed,
                                    report.subject_dict(data.meta), provenance=prov,
                                    quality=assess_subject(data, results))
        if plot:
            report.write_fit_png(outs.tmp / "fit.png", data.meta.subject_id, results,
                                 _load_json(src / "truth.json"))
        report.write_params(outs.tmp / "params.json", params)
        outs.commit()
        return report.summary_row(name, json.loads(json.dumps(params, default=float)),
                                  run="identified", elapsed_s=elapsed)
    except Exception as exc:  # noqa: BLE001 - one subject's failure must not stop the batch
        known = isinstance(exc, FesmskError)
        msg = str(exc) if known else f"internal error {type(exc).__name__}: {exc}"
        _failure_set(dest, exc, msg, None if known else traceback.format_exc(), outs)
        return report.summary_row(name, None, "failed", msg, time.perf_counter() - t0,
                                  run="identified")
    except BaseException:           # KeyboardInterrupt: old results kept, marked stale
        outs.abort("interrupted")
        raise


def _result(future, subject_dir, out_dir) -> dict:
    """The summary row of a finished task; a task that died outside :func:`identify_one`'s
    own handling (a worker process killed, a lost Dask worker) becomes a failed row, so the
    other subjects and summary.csv are kept."""
    try:
        return future.result()
    except Exception as exc:  # noqa: BLE001 - one subject's failure must not stop the batch
        from fesmsk.ocp.identification import report  # noqa: PLC0415
        name = Path(subject_dir).name
        msg = f"worker error {type(exc).__name__}: {exc}"
        _failure_set(Path(out_dir) / name, exc, msg, None)
        return report.summary_row(name, None, "failed", msg, run="identified")


def _progress(total: int, enabled: bool):
    from tqdm import tqdm  # noqa: PLC0415
    return tqdm(total=total, desc="subjects", unit="subject", file=sys.stderr,
                disable=not enabled)


def _run(dirs, out_dir, force, workers, scheduler, tls, progress, plot, config) -> BatchRows:
    from fesmsk.ocp.identification import executors, report  # noqa: PLC0415

    rows = BatchRows()
    t_start = time.time() - 1.0        # file times have a coarse resolution on some systems
    bar = _progress(len(dirs), progress)

    def done(d, fut):
        rows.append(_result(fut, d, out_dir))
        bar.update(1)

    def stopped(d, started):
        rows.append(report.summary_row(Path(d).name, None, "interrupted", "",
                                       run="stopped while running" if started else "not started"))
        bar.update(1)

    def here(d):
        rows.append(identify_one(str(d), str(out_dir), force, plot, config))
        bar.update(1)

    if scheduler is not None:
        with executors.dask_client(scheduler, tls) as client:
            cap = max(1, sum(client.nthreads().values()))
            flag = executors.run_tasks(
                dirs, lambda d: client.submit(identify_one, str(d), str(out_dir), force, plot,
                                              config, pure=False,
                                              key=f"identify-{Path(d).name}-{time.time_ns()}"),
                cap, done, stopped)
    elif workers == 0:
        flag = executors.run_tasks(dirs, None, 1, done, stopped, in_process=here)
    else:
        ex, kill = executors.pool(workers)
        try:
            flag = executors.run_tasks(
                dirs, lambda d: ex.submit(identify_one, str(d), str(out_dir), force, plot,
                                          config), workers, done, stopped, kill)
        finally:
            ex.shutdown(wait=True, cancel_futures=True)
    bar.close()
    rows.interrupted_by = flag.signum
    if flag.signum is not None:
        _finished_on_disk(rows, out_dir, t_start)
    return rows


def _finished_on_disk(rows, out_dir, t_start: float) -> None:
    """After an interrupt, a subject reported as stopped while running whose result set was
    committed by this run (a params.json or error.json newer than the run's start, no
    STALE.json) had in fact finished: report what it wrote."""
    from fesmsk.io.outset import STALE_NAME  # noqa: PLC0415
    from fesmsk.ocp.identification import report  # noqa: PLC0415
    for i, r in enumerate(rows):
        if r["status"] != "interrupted" or r["run"] != "stopped while running":
            continue
        d = Path(out_dir) / r["subject"]
        if (d / STALE_NAME).exists():
            continue
        params, err = d / "params.json", d / "error.json"
        if params.is_file() and params.stat().st_mtime >= t_start:
            rows[i] = report.summary_row(r["subject"], _load_json(params),
                                         run="identified (finished as the run stopped)")
        elif err.is_file() and err.stat().st_mtime >= t_start:
            e = _load_json(err) or {}
            rows[i] = report.summary_row(r["subject"], None, "failed", str(e.get("error", "")),
                                         run="identified (finished as the run stopped)")


def folder_rows(out_dir: Path, skip: set) -> list[dict]:
    """Summary rows of subject folders in ``out_dir`` that this run did not touch."""
    from fesmsk.ocp.identification import report  # noqa: PLC0415
    out = []
    for d in sorted(p for p in out_dir.iterdir() if p.is_dir() and not p.name.startswith(".")):
        if d.name in skip:
            continue
        params, err = _load_json(d / "params.json"), _load_json(d / "error.json")
        if isinstance(params, dict):
            out.append(report.summary_row(d.name, params, run="earlier run"))
        elif isinstance(err, dict):
            out.append(report.summary_row(d.name, None, "failed", str(err.get("error", "")),
                                          run="earlier run"))
    return out


#: two subjects whose torque recordings correlate above this are flagged as near duplicates
DUPLICATE_CORRELATION = 0.99


def near_duplicates(dirs) -> dict:
    """{subject: [other subjects]} whose torque.csv recordings (same length) correlate above
    :data:`DUPLICATE_CORRELATION` (Pearson): one subject's data copied as another's, perhaps
    with noise added. Unreadable files are skipped (the subject's own task reports them)."""
    import numpy as np  # noqa: PLC0415
    series = {}
    for d in dirs:
        try:
            with open(Path(d) / "torque.csv", encoding="utf-8") as fh:
                head = fh.readline().strip().split(",")
                col = head.index("torque_Nm")
                y = np.array([float(line.split(",")[col]) for line in fh if line.strip()])
        except (OSError, ValueError, IndexError, UnicodeDecodeError):
            continue
        if y.size > 10 and np.all(np.isfinite(y)) and np.std(y) > 0:
            series[Path(d).name] = y
    out: dict = {}
    names = sorted(series)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            if series[a].size == series[b].size and \
                    np.corrcoef(series[a], series[b])[0, 1] > DUPLICATE_CORRELATION:
                out.setdefault(a, []).append(b)
                out.setdefault(b, []).append(a)
    return out


def write_summary(out_dir: Path, rows) -> Path:
    rows = sorted(rows, key=lambda r: r["subject"])
    fields = ["subject", "status", "reason", "run", "error", "elapsed_s", "source"]
    for r in rows:
        fields += [k for k in r if k not in fields]
    return write_csv(out_dir / "summary.csv", [{k: ("" if r.get(k) is None else r.get(k))
                                                for k in fields} for r in rows],
                     fieldnames=fields)


def run_batch(data_dirs, out_dir, workers: int | None = None, scheduler: str | None = None,
              force: bool = False, progress: bool = True, plot: bool = True,
              config: dict | None = None, tls: dict | None = None) -> BatchRows:
    """Identify every subject under ``data_dirs`` into ``out_dir``; write summary.csv; rows.

    ``tls``: {"ca", "cert", "key"} files for a ``tls://`` scheduler.
    """
    from fesmsk.io.lock import FolderLock  # noqa: PLC0415
    from fesmsk.io.outset import check_batch_folder  # noqa: PLC0415
    from fesmsk.ocp.identification.executors import check_scheduler  # noqa: PLC0415

    if workers is not None and scheduler is not None:
        raise InputError("workers", workers, "give either --workers or --scheduler, not both")
    w = (os.cpu_count() or 1) if workers is None else int(workers)
    if w < 0:
        raise InputError("workers", workers, "must be >= 0 (0 = run in this process)")
    if scheduler is not None:           # the options first, then the data
        for line in check_scheduler(scheduler, tls):
            print(line, file=sys.stderr)
    elif tls:
        raise InputError("--scheduler-tls-ca/--cert/--key", sorted(k for k, v in tls.items()
                                                                   if v),
                         "apply only with --scheduler tls://HOST:PORT")
    dirs = find_subjects(data_dirs)
    names = [d.name for d in dirs]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise InputError("subject folders", sorted(dup), "must have distinct names (each gets "
                         "OUT/<name>/)")
    out_dir = check_batch_folder(out_dir, "identify", "--out", inputs=list(data_dirs) + dirs,
                                 own_files=("summary.csv", "spec.json"))
    lock = FolderLock(out_dir, "identify").acquire()   # before anything is created
    created = not out_dir.exists()
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        rows = _run(dirs, out_dir, force, min(w, len(dirs)) if w else 0, scheduler, tls,
                    progress, plot, config)
        rows.sort(key=lambda r: r["subject"])
        dup = near_duplicates(dirs)
        for r in rows:
            r["near_duplicate_of"] = " ".join(dup.get(r["subject"], []))
        for a in sorted(dup):
            if a < min(dup[a]):
                print(f"warning: subject {a}'s torque recording correlates above "
                      f"{DUPLICATE_CORRELATION} with {', '.join(dup[a])}'s: the same data "
                      "twice? (summary.csv: near_duplicate_of)", file=sys.stderr)
        write_summary(out_dir, list(rows) + folder_rows(out_dir, {r["subject"] for r in rows}))
    except BaseException:
        if created and out_dir.is_dir() and not any(out_dir.iterdir()):
            out_dir.rmdir()              # e.g. an unreachable scheduler: leave nothing behind
        raise
    finally:
        lock.release()
    return rows
