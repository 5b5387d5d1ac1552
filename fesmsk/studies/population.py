"""A virtual-population campaign: synthesize → identify → seat study → optimal pattern, per subject.

Population model (:class:`PopulationModel`; every draw from one seeded stream per subject,
so subject i is the same whatever N, the workers or a resume):

* sex: female with probability ``female_fraction`` (0.5);
* height: normal per sex, adults, male 1.77 ± 0.07 m, female 1.64 ± 0.065 m (NCD Risk Factor
  Collaboration 2016, eLife 5:e13410, European cohorts born 1980–1996), clipped to ±2.5 SD
  and to :data:`fesmsk.anthropometry.HEIGHT_RANGE_M`;
* mass: from a BMI normal 24.5 ± 3.5 kg/m² (NCD-RisC 2017, Lancet 390:2627, European adults),
  clipped to 18.5–35 kg/m²;
* segment lengths: Winter (2009) proportions, thigh 0.245 H and knee → pedal 0.285 H (the
  tables of :mod:`fesmsk.anthropometry`, as the seat study's subjects);
* Ding 2007 parameters: the literature ranges of :mod:`fesmsk.ocp.identification.synthetic`
  (τ1 = 60.6 ms × U(0.75, 1.25), Ding 2007's mean; K_m = 0.137 × U(0.75, 1.25), Ding 2007;
  τ2 ~ U(20, 80) ms around Ding 2003's 60 ms; a_max quadriceps U(3500, 6000), hamstrings
  U(2000, 4000) N/s, the spread of Coelho 2025's identified subjects), measured by the
  ``coelho2025+frequency`` protocol with 0.05 N·m noise.

Stages (:data:`STAGES`), each a module-level function of (root, subject id) that writes its
outputs under ``root/<stage>/<id>/`` and returns one row; the row is written last, atomically,
as ``root/rows/<stage>/<id>.json``, which is what makes a rerun skip finished work:

* ``synth``: the subject's isometric data folder (``fesmsk-isometric``) and truth.json;
* ``identify``: :func:`fesmsk.ocp.identification.batch.identify_one` (every gate), plus the
  relative errors of τ1, τ2, K_m against the truth;
* ``seat``: the Jafari 2022 seat study (:class:`~fesmsk.studies.specs.SeatStudy`, method 1,
  refined) on the identified subject's segment lengths and Anderson groups, on a reduced
  grid (:data:`SEAT_GRID`: 2 cm seat and crank steps, 0.1 rad trunk steps);
* ``pattern``: the optimal stimulation pattern (:class:`~fesmsk.studies.specs.PredictiveStudy`,
  Coelho 2025's 3 s problem from a rolling start at 4.4 rad/s) on the identified subject's
  plant, on the cycle at the subject's seat-stage optimum (:func:`seat_cycle`; the seat
  stage is limited to the knee and hip flexion its plant accepts,
  :func:`plant_flexion_limits_deg`); CasADi VM, since each subject's plant is different (a
  compiled plant per subject would cost seconds of gcc each).

A failing stage keeps its reason in its row (status ``failed``) and stops only that subject's
later stages. :func:`run_population` drives the graph on :class:`fesmsk.parallel.TaskRunner`
(a process pool, or Dask with a scheduler): a subject's next stage is submitted when its
previous one finishes, with at most a few tasks per worker in flight, so the driver holds
only rows, never results.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from fesmsk.errors import InputError

STAGES = ("synth", "identify", "seat", "pattern")
#: the reduced seat grid of the campaign (docs/seat_study.md: the study's grid is 1 cm)
SEAT_GRID = {"seat_step_cm": 2.0, "crank_step_cm": 2.0, "trunk_step_rad": 0.1}
#: duration (s) of the optimal-pattern problem (Coelho 2025's 3 s horizon)
PATTERN_DURATION_S = 3.0


@dataclass(frozen=True)
class PopulationModel:
    """The stated population (see the module doc for the sources)."""

    female_fraction: float = 0.5
    height_male_m: tuple[float, float] = (1.77, 0.07)
    height_female_m: tuple[float, float] = (1.64, 0.065)
    bmi_kg_m2: tuple[float, float] = (24.5, 3.5)
    bmi_range_kg_m2: tuple[float, float] = (18.5, 35.0)
    noise_Nm: float = 0.05

    def draw(self, rng: np.random.Generator) -> dict:
        """{sex, height_m, mass_kg} of one subject."""
        from fesmsk.anthropometry import HEIGHT_RANGE_M, MASS_RANGE_KG  # noqa: PLC0415
        sex = "female" if rng.uniform() < self.female_fraction else "male"
        mu, sd = self.height_female_m if sex == "female" else self.height_male_m
        h = float(np.clip(mu + sd * np.clip(rng.standard_normal(), -2.5, 2.5),
                          *HEIGHT_RANGE_M))
        bmi = float(np.clip(self.bmi_kg_m2[0] + self.bmi_kg_m2[1] * rng.standard_normal(),
                            *self.bmi_range_kg_m2))
        mass = float(np.clip(bmi * h * h, *MASS_RANGE_KG))
        return {"sex": sex, "height_m": round(h, 4), "mass_kg": round(mass, 2)}


def subject_ids(n: int) -> list[str]:
    return [f"P{i + 1:05d}" for i in range(int(n))]


def _row_path(root: Path, stage: str, sid: str) -> Path:
    return Path(root) / "rows" / stage / f"{sid}.json"


def finished_row(root, stage: str, sid: str) -> dict | None:
    """The row of a stage that finished (ok or failed) in an earlier run, else None."""
    p = _row_path(Path(root), stage, sid)
    if not p.is_file():
        return None
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError):       # a torn file cannot exist (atomic), but be safe
        return None


def _finish(root: Path, stage: str, sid: str, row: dict) -> dict:
    from fesmsk.io.atomic import write_json  # noqa: PLC0415
    p = _row_path(root, stage, sid)
    p.parent.mkdir(parents=True, exist_ok=True)
    write_json(p, row)
    return row


def _staged(stage):
    """Wrap a stage: timing, failure → row with the reason, the row written last."""
    def decorate(fn):
        def run(root, sid, *args):
            root = Path(root)
            t0 = time.perf_counter()
            try:
                row = {"subject": sid, "status": "ok", "reason": "", **fn(root, sid, *args)}
            except Exception as exc:  # noqa: BLE001 - one subject's failure never stops others
                row = {"subject": sid, "status": "failed",
                       "reason": f"{type(exc).__name__}: {exc}"}
            row["stage"] = stage
            row["seconds"] = round(time.perf_counter() - t0, 4)
            return _finish(root, stage, sid, row)
        run.__name__ = run.__qualname__ = f"stage_{stage}"
        return run
    return decorate


def _subject_index(sid: str) -> int:
    return int(sid[1:]) - 1


@_staged("synth")
def stage_synth(root: Path, sid: str, seed: int, model: dict) -> dict:
    from fesmsk.io.atomic import write_json  # noqa: PLC0415
    from fesmsk.io.isometric import write_subject  # noqa: PLC0415
    from fesmsk.ocp.identification.synthetic import make_subject  # noqa: PLC0415
    pm = PopulationModel(**model)
    i = _subject_index(sid)
    person = pm.draw(np.random.default_rng([int(seed), i, 1]))
    meta, trials, truth = make_subject(
        np.random.default_rng([int(seed), i, 2]), sid, pm.noise_Nm,
        iso_rng=np.random.default_rng([int(seed), i, 7]),
        freq_rng=np.random.default_rng([int(seed), i, 11]), **person)
    truth.update(seed=int(seed), protocol="coelho2025+frequency", population=asdict(pm))

    def write(folder):
        write_subject(folder, meta, trials)
        write_json(folder / "truth.json", truth)

    _write_set(root / "data" / sid, write)   # a folder of an interrupted run: replaced whole
    return person


def _truth(root: Path, sid: str) -> dict:
    return json.loads((root / "data" / sid / "truth.json").read_text(encoding="utf-8"))


@_staged("identify")
def stage_identify(root: Path, sid: str) -> dict:
    from fesmsk.ocp.identification.batch import identify_one  # noqa: PLC0415
    r = identify_one(str(root / "data" / sid), str(root / "identify"), plot=False)
    if r["status"] == "failed":
        raise RuntimeError(r.get("error") or r.get("reason") or "identification failed")
    truth = _truth(root, sid)["muscles"]
    out = {"quality": r["status"], "quality_reason": r["reason"],
           "identify_seconds": r.get("elapsed_s")}
    for m in ("quadriceps", "hamstrings"):
        for n in ("tau1_s", "tau2_s", "km"):
            est, tru = r.get(f"{m}_{n}"), truth.get(m, {}).get(n)
            out[f"{m}_{n}"] = est
            out[f"{m}_{n}_error_rel"] = (est - tru) / tru if est is not None and tru else None
    return out


def plant_flexion_limits_deg(params: Path) -> dict:
    """The knee and hip flexion maxima (deg) of the subject's own body model (its URDF's
    joint limits, which the cycle plant checks over the revolution): the seat stage's
    clinical limits, so that its optimum is a geometry the pattern stage's plant accepts
    (Jafari's constraints alone allowed e.g. 151° of knee flexion against the URDF's 150°)."""
    import math  # noqa: PLC0415

    from fesmsk.anthropometry import segment_table  # noqa: PLC0415
    from fesmsk.ergometers.assembly import body_joint_limits  # noqa: PLC0415
    from fesmsk.studies.specs import IdentifiedSubject, SubjectSpec  # noqa: PLC0415
    person, _ = SubjectSpec(identified=IdentifiedSubject.from_file(params)).resolve()
    lim = body_joint_limits(segment_table(person))
    return {f"{j}_flexion_max_deg": math.degrees(min(lim[f"{j}_flexion_{s}"][1]
                                                     for s in ("r", "l")))
            for j in ("knee", "hip")}


@_staged("seat")
def stage_seat(root: Path, sid: str) -> dict:
    from fesmsk.design.seat.config import options_from_mapping  # noqa: PLC0415
    from fesmsk.studies.specs import SeatStudy  # noqa: PLC0415
    params = root / "identify" / sid / "params.json"
    limits = plant_flexion_limits_deg(params)
    opts = options_from_mapping({"subject": {"params_file": str(params), "name": sid},
                                 "grid": {**SEAT_GRID, **limits}, "methods": [1],
                                 "refine": True, "figures": False, "sensitivity": False,
                                 "workers": 1})
    study = SeatStudy(subjects=tuple(opts.subjects.values()), grid=opts.spec, methods=(1,),
                      refine=True, figures=False, sensitivity=False)
    res = study.run(workers=1)
    _write_set(root / "seat" / sid, res.write)
    m1 = res.results[0].methods[1]
    cfg = (m1.refined.config if m1.refined is not None else m1.config).scalar()
    s = opts.subjects[sid]
    return {"height_m": s.height_m, "l_x_m": cfg[0], "l_y_m": cfg[1], "l_cr_m": cfg[2],
            "q_tr_rad": cfg[3], "psi": m1.refined.psi if m1.refined is not None else m1.psi,
            "refine_status": m1.refined.status if m1.refined is not None else "", **limits}


def seat_cycle(seat_row: dict):
    """The cycle at a seat-stage optimum: Jafari's (l_x, l_y, l_cr, q_tr) are the plant's
    (seat_x, seat_y, crank length, trunk angle) — the same hip-relative crank centre and
    trunk-to-ground angle, both through :func:`fesmsk.ergometers.cycle.leg_kinematics`
    (tests/test_population.py checks the two models' knee range at the optimum)."""
    from fesmsk.studies.specs import CycleSpec  # noqa: PLC0415
    return CycleSpec(seat_x_m=float(seat_row["l_x_m"]), seat_y_m=float(seat_row["l_y_m"]),
                     crank_length_m=float(seat_row["l_cr_m"]),
                     trunk_rad=float(seat_row["q_tr_rad"]))


@_staged("pattern")
def stage_pattern(root: Path, sid: str) -> dict:
    from fesmsk.studies.specs import IdentifiedSubject, PredictiveStudy, SubjectSpec  # noqa: PLC0415
    ident = IdentifiedSubject.from_file(root / "identify" / sid / "params.json")
    seat = finished_row(root, "seat", sid)
    if seat is None or seat.get("status") != "ok":
        raise RuntimeError("no seat-stage optimum for this subject")
    study = PredictiveStudy(subject=SubjectSpec(identified=ident, name=sid),
                            ergometer=seat_cycle(seat), duration_s=PATTERN_DURATION_S,
                            codegen="off")
    res = study.run()
    _write_set(root / "pattern" / sid, res.write)
    summ = res.summary()
    t = summ["targets"]
    out = {"ipopt_status": summ["ipopt_status"], "ipopt_iterations": summ["ipopt_iterations"],
           "cadence_achieved_rad_s": t["cadence_achieved_rad_s"],
           "power_achieved_W": t.get("power_achieved_W"),
           "target_met": t["target_met"]}
    out.update({f"mean_pulse_width_us_{m}": v for m, v in summ["mean_pulse_width_us"].items()})
    return out


def _write_set(dest: Path, write) -> None:
    """``write(tmp)`` into a temporary sibling folder, then renamed to ``dest`` (atomic)."""
    import shutil  # noqa: PLC0415
    import tempfile  # noqa: PLC0415
    dest.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=dest.parent, prefix=f".{dest.name}.") as tmp:
        out = Path(tmp) / dest.name
        out.mkdir()
        write(out)
        if dest.exists():
            shutil.rmtree(dest)
        out.rename(dest)


STAGE_FUNCTIONS = {"synth": stage_synth, "identify": stage_identify, "seat": stage_seat,
                   "pattern": stage_pattern}


def run_population(n: int, out, workers: int | None = None, scheduler: str | None = None,
                   seed: int = 1, stages=STAGES, model: PopulationModel = PopulationModel(),
                   progress: bool = True, tls: dict | None = None, in_flight: int = 4) -> dict:
    """Run the campaign of ``n`` subjects into folder ``out``; resumable (see the module doc).

    Returns {stage: [rows in subject order]} and writes ``tables/<stage>.csv``,
    ``summary.json`` and the report figures (:mod:`fesmsk.studies.population_report`).
    """
    from fesmsk.errors import check_range  # noqa: PLC0415
    from fesmsk.parallel import TaskRunner  # noqa: PLC0415
    n = int(check_range("subjects", n, 1, 100000))
    stages = tuple(stages)
    for s in stages:
        if s not in STAGES:
            raise InputError("stages", s, f"one of {', '.join(STAGES)}")
    order = [s for s in STAGES if s in stages]
    if order != list(STAGES[:len(order)]):
        raise InputError("stages", stages, f"a prefix of {', '.join(STAGES)} (each stage needs "
                                           "the one before)")
    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    ids = subject_ids(n)
    rows: dict[str, dict[str, dict]] = {s: {} for s in order}
    bars = _bars(order, n, progress)
    t_wall0 = time.perf_counter()
    model_d = asdict(model)

    def args_of(stage, sid):
        return (str(root), sid, seed, model_d) if stage == "synth" else (str(root), sid)

    def after(stage, sid, row):
        rows[stage][sid] = row
        bars[stage].update(1)
        i = order.index(stage)
        if row["status"] == "ok" and i + 1 < len(order):
            return order[i + 1]
        if row["status"] != "ok":        # later stages of this subject are not run
            for s in order[i + 1:]:
                rows[s][sid] = {"subject": sid, "stage": s, "status": "skipped",
                                "reason": f"{stage} failed"}
                bars[s].update(1)
        return None

    queue = []                                   # (stage, sid) ready to submit
    for sid in ids:
        stage = order[0]
        while stage is not None:
            done = finished_row(root, stage, sid)
            if done is None:
                queue.append((stage, sid))
                break
            stage = after(stage, sid, done)
    try:
        with TaskRunner(workers, scheduler, tls) as runner:
            limit = max(1, in_flight * runner.n_parallel)
            running: dict = {}
            while queue or running:
                while queue and len(running) < limit:
                    stage, sid = queue.pop(0)
                    running[runner.submit(STAGE_FUNCTIONS[stage], *args_of(stage, sid))] = \
                        (stage, sid)
                done, _ = runner.wait_any(running)
                for f in done:
                    stage, sid = running.pop(f)
                    try:
                        row = f.result()
                    except Exception as exc:  # noqa: BLE001 - a lost worker, not the stage
                        # not written to rows/: the task did not run to its end, so a rerun
                        # does it again (a stage's own failure is final and written)
                        row = {"subject": sid, "stage": stage, "status": "failed",
                               "reason": f"worker: {type(exc).__name__}: {exc}"}
                    nxt = after(stage, sid, row)
                    if nxt is not None:
                        queue.insert(0, (nxt, sid))     # depth first: finish subjects
    finally:
        for b in bars.values():
            b.close()
    wall = time.perf_counter() - t_wall0
    ordered = {s: [rows[s][sid] for sid in ids if sid in rows[s]] for s in order}
    from fesmsk.studies.population_report import write_report  # noqa: PLC0415
    write_report(root, ordered, wall_s=wall, n=n, seed=seed, model=model_d,
                 workers=workers, scheduler=scheduler)
    return ordered


def _bars(order, n, enabled):
    import sys  # noqa: PLC0415

    from tqdm import tqdm  # noqa: PLC0415
    return {s: tqdm(total=n, desc=f"{s:>8}", unit="subject", file=sys.stderr,
                    disable=not enabled, position=i, leave=True)
            for i, s in enumerate(order)}
