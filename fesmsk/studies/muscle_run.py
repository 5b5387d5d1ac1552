"""Runs of the muscle specs (:class:`~fesmsk.studies.specs.MuscleSimulation`,
:class:`~fesmsk.studies.specs.MusclePlot`, :class:`~fesmsk.studies.specs.MomentArmTable`):
computed in process, written by the result's ``write``.

- a FES force response (Ding 2003 / 2007 with or without fatigue, Riener's chain) to a
  constant-frequency train with a piecewise-constant pulse-width schedule: ``force.csv``;
- the curve figures (Anderson, De Groote, Riener, Ding pulse trains; with ``moment_arms`` the
  moment arms and crank torques of a subject's muscle set);
- the moment-arm table of a muscle set on a subject's scaled body (hip × knee grid).

A single-file command (``fesmsk muscle simulate --out F.csv``, ``muscle moment-arms``) writes
its spec beside the file as ``F.spec.json`` (:func:`spec_path_of`); ``fesmsk run`` of such a
spec writes a folder with the table under its default name and spec.json.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["MuscleSimulationResult", "MusclePlotResult", "MomentArmResult",
           "run_muscle_simulation", "run_muscle_plot", "run_moment_arms", "spec_path_of"]


def spec_path_of(table_path) -> Path:
    """``F.spec.json`` beside the single table ``F.csv`` a command wrote."""
    p = Path(table_path)
    return p.with_name(p.stem + ".spec.json")


class OneFileResult:
    """A result that is one file (a table, an HTML snapshot): subclasses give ``FILE_NAME``
    (its name in a ``fesmsk run`` folder) and ``_write_to(path) -> Path``; ``spec`` and
    ``path`` are their fields."""

    FILE_NAME = ""

    def write_file(self, path) -> Path:
        """The file at ``path`` and its spec beside it (``F.spec.json``)."""
        from fesmsk.io.specs import write_spec  # noqa: PLC0415
        self.path = Path(self._write_to(path))
        write_spec(spec_path_of(self.path), self.spec)
        return self.path

    def write(self, out) -> Path:
        """Into folder ``out``: the file under ``FILE_NAME`` and spec.json (``fesmsk run``)."""
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415
        out = Path(out)
        self.path = Path(self._write_to(out / self.FILE_NAME))
        write_spec(out / SPEC_FILE, self.spec)
        return out


# ------------------------------------------------------------------------------ simulation

@dataclass
class MuscleSimulationResult(OneFileResult):
    spec: object
    columns: dict
    #: one line: force at 1 s (or the end), final and peak force
    message: str = ""
    path: Path | None = None
    FILE_NAME = "force.csv"

    def _write_to(self, path) -> Path:
        from fesmsk.io.atomic import write_csv  # noqa: PLC0415
        return write_csv(path, columns=self.columns)


def _widths_at(times, schedule_t, schedule_w):
    return schedule_w[np.searchsorted(schedule_t, times, side="right") - 1]


def run_muscle_simulation(spec) -> MuscleSimulationResult:
    """Simulate the force response of ``spec`` (a checked MuscleSimulation)."""
    from fesmsk.errors import InputError  # noqa: PLC0415
    from fesmsk.muscles.activation import ding2003, ding2007, riener  # noqa: PLC0415
    from fesmsk.muscles.activation.pulses import pulse_train  # noqa: PLC0415

    dur, dt_out, freq = spec.duration_s, spec.sample_s, spec.frequency_hz
    if spec.pulse_widths_us:
        sched = np.asarray(spec.pulse_widths_us, float)
        sched_t, sched_w = sched[:, 0], sched[:, 1] * 1e-6
    t_out = np.arange(0.0, dur + 0.5 * dt_out, dt_out)
    t_out[-1] = min(t_out[-1], dur)
    cols = {}
    if spec.model == "riener":
        params = riener.load_params(spec.muscle, spec.params or "muscles/riener_abdulla2021.yaml")
        widths = _widths_at(t_out, sched_t, sched_w)
        tr = riener.simulate(t_out, widths, freq, params)
        cols["pulse_width_us"] = widths * 1e6
    else:
        pt = pulse_train(freq, dur)
        if pt.size == 0:
            raise InputError("duration_s", dur, f"must hold at least one pulse period "
                             f"(1/f = {1.0 / freq:g} s at {freq:g} Hz)")
        fat = None
        if spec.model.startswith("ding2003"):
            params, fat_p = ding2003.load_params(spec.params or "muscles/ding2003.yaml")
            fat = fat_p if spec.model.endswith("fatigue") else None
            tr = ding2003.simulate(pt, dur, params, fat, t_eval_s=t_out)
        else:
            params = ding2007.load_params(spec.params or "muscles/ding2007.yaml")
            if np.all(sched_w <= params.pd0_s):
                raise InputError("pulse_width_us", float(np.max(sched_w)) * 1e6,
                                 f"every pulse is at or below the model's threshold p_d0 = "
                                 f"{params.pd0_s * 1e6:.1f} µs and evokes no force (a ms/µs "
                                 "slip?)")
            if spec.model.endswith("fatigue"):
                fat = ding2003.load_params()[1]
            widths = _widths_at(pt, sched_t, sched_w)
            tr = ding2007.simulate(pt, widths, dur, params, fat, t_eval_s=t_out)
            k = np.searchsorted(pt, tr.t, side="right") - 1
            cols["pulse_width_us"] = np.where(k >= 0, widths[np.clip(k, 0, None)], 0.0) * 1e6
    names = {"e": "calcium_drive_e", "c_N": "calcium_c_N", "F_N": None}
    out = {"time_s": tr.t, "force_N": tr.force_N}
    for k, v in tr.states.items():
        if names.get(k, k) is not None:
            out[names.get(k, k)] = v
    out.update(cols)
    i1 = int(np.argmin(np.abs(tr.t - min(1.0, dur))))
    msg = (f"{spec.model}: {len(tr.t)} rows; force at t = {tr.t[i1]:.3f} s: "
           f"{tr.force_N[i1]:.2f} N; final {tr.force_N[-1]:.2f} N; peak {tr.force_N.max():.2f} N")
    return MuscleSimulationResult(spec, out, msg)


# ----------------------------------------------------------------------------------- plots

@dataclass
class MusclePlotResult:
    spec: object
    paths: tuple = field(default_factory=tuple)

    def write(self, out) -> Path:
        """The PNGs into folder ``out`` (spec.json beside them)."""
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415
        from fesmsk.viz.muscle_plots import (plot_curves, plot_ding_response,  # noqa: PLC0415
                                             plot_moment_arms)
        out = Path(out)
        paths = plot_curves(out) + plot_ding_response(out)
        if self.spec.moment_arms:
            s = self.spec
            paths += plot_moment_arms(out, s.height_m, s.mass_kg, s.sex, s.table, s.muscle_set)
        write_spec(out / SPEC_FILE, self.spec)
        self.paths = tuple(paths)
        return out


def run_muscle_plot(spec) -> MusclePlotResult:
    """The figures are drawn by ``write`` (they are the result)."""
    return MusclePlotResult(spec)


# ----------------------------------------------------------------------------- moment arms

@dataclass
class MomentArmResult(OneFileResult):
    spec: object
    rows: list
    n_muscles: int
    path: Path | None = None
    FILE_NAME = "moment_arms.csv"

    def _write_to(self, path) -> Path:
        from fesmsk.io.atomic import write_csv  # noqa: PLC0415
        from fesmsk.muscles.geometry_table import COLUMNS  # noqa: PLC0415
        return write_csv(path, rows=self.rows, fieldnames=COLUMNS)


def run_moment_arms(spec) -> MomentArmResult:
    from fesmsk.muscles.geometry_table import moment_arm_table, subject_geometry  # noqa: PLC0415
    g = subject_geometry(spec.height_m, spec.mass_kg, spec.sex, spec.table, spec.muscle_set,
                         (spec.side,))
    return MomentArmResult(spec, moment_arm_table(g, spec.side), len(g.names))
