"""FES-cycling forward-simulation benchmark: real-time factor and speed-up over a naive loop.

Run: ``python benchmarks/simulation.py [--seconds 30]``. For a 1.75 m, 70 kg subject on the
Rothe-standard recumbent seat with the Coelho 2025 crank load, Abdulla 2021's flywheel and
the trike-on-trainer inertia (the CLI defaults), 10 stimulated muscles (Ding 2007 + Hill
paths), Silder 2007 passive joints, closed-loop Ramos QHG-PI on Rothe windows:

1. full run: wall time per simulated second (real-time factor, < 1 is faster than real time)
   of ``fesmsk.sim.simulate`` (one cached ``mapaccum`` call per event interval), and the
   one-off plant compile;
2. per RK4 substep, the same dynamics three ways: (a) naive Python — numpy/Pinocchio per stage
   (``AssembledModel.q_from_reduced``/``dq_dx``/``d2q_dx2``, ``pin.crba``/``pin.rnea`` for
   M_red and h_red, the numpy ``MuscleLayer``, the numpy passive model, the Ding force rhs),
   (b) the plant's CasADi substep called once per substep, (c) ``mapaccum`` over 10 substeps;
   the crank accelerations of (a) and the plant are compared, times printed with ratios
   against (a) measured in the same run;
3. ``--controllers`` (default on; ``--no-controllers`` skips): one 30 s run of the Ramos 2017
   protocol (``--reference-profile ramos2017``, 1.80 m, 75 kg) per closed-loop controller of
   issue 11 — the PI/PID/PI+OSC/fuzzy presets, Rothe's RST on his encoder chain and the
   staircase, the open loop — each built as ``fesmsk simulate`` builds it, wall time of the
   run (plant compiled beforehand, as in a study) against the 10 s target and Ramos's
   ~15 min per OpenSim run (ratio printed).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _timing import best_of as _best  # benchmarks/ is on sys.path when run as a script

MUSCLES = tuple(f"{m}_{s}" for s in ("r", "l")
                for m in ("rect_fem", "vasti", "hamstrings", "bifemsh", "glut_max"))


def build():
    from fesmsk.anthropometry import Subject, segment_table
    from fesmsk.ergometers.drivetrain import Tricycle
    from fesmsk.ergometers.seats import default_cycle_geometry
    from fesmsk.plants import compile_plant, nominal_cycling_spec

    table = segment_table(Subject(1.75, 70.0, "male"))
    g = default_cycle_geometry(table, vehicle=Tricycle(rolling_coefficient=0.0))
    return compile_plant(nominal_cycling_spec(table, g, muscles=MUSCLES))


def controller(plant):
    """Rothe 2001 windows + Ramos 2017 QHG-PI (braking 0.59) at 35 rpm, ideal sensor."""
    from fesmsk.control.build import closed_loop, rothe_windows
    from fesmsk.control.laws import PIDLaw
    from fesmsk.control.pid import RAMOS2017_GAINS
    from fesmsk.units import RPM_TO_RAD_S

    law = PIDLaw(RAMOS2017_GAINS["qhg-pi"], 0.02, braking=True)
    return closed_loop(plant, law, rothe_windows(plant), 35 * RPM_TO_RAD_S, braking_gain=0.59)


def naive_rhs(plant, layer, data, x, A, calcium):
    """dx/dt with numpy + Pinocchio numeric algorithms (the per-step Python baseline)."""
    import pinocchio as pin

    from fesmsk.muscles import curves
    from fesmsk.muscles.activation.ding2003 import force_rhs

    asm, spec = plant.assembled, plant.spec
    nm = len(plant.muscles)
    th, w, F = float(x[0]), float(x[1]), x[2:2 + nm]
    q, J, dJ = asm.q_from_reduced(th), asm.dq_dx(th), asm.d2q_dx2(th)
    M = pin.crba(asm.model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    veh = spec.geometry.vehicle
    I_v = veh.reflected_inertia_kgm2(spec.table.total_mass_kg) if veh else 0.0
    m_red = J @ M @ J + I_v
    h_red = J @ pin.rnea(asm.model, data, q, J * w, dJ * w ** 2)
    gain = spec.fes_strength / np.array(plant.reference_force_N)
    act = np.clip(gain * F, 0.0, 1.0)
    tau = layer.joint_torques(q, J * w, act) - layer.joint_torques(q, J * w, 0.0 * act)
    tc = J @ tau
    tp = 0.0
    for s in "rl":
        ih, ik = (asm.joint_q_index(f"{j}_{s}") for j in ("hip_flexion", "knee_flexion"))
        vh, vk = (asm.model.joints[asm.model.getJointId(f"{j}_{s}")].idx_v
                  for j in ("hip_flexion", "knee_flexion"))
        mh, mk, _ = curves.silder2007_passive_moments(q[ih], q[ik],
                                                      spec.geometry.ankle_dorsiflexion_rad)
        tp += J[vh] * mh + J[vk] * mk - curves.PASSIVE_DAMPING_NMS_PER_RAD * (J[vh] ** 2 + J[vk] ** 2) * w
    L = spec.geometry.load
    tl = -L.coulomb_Nm * np.tanh(w / spec.coulomb_smoothing_rad_s) - L.viscous_Nms_per_rad * w
    acc = (tc + tp + tl - h_red) / m_red
    p = spec.muscles[0].ding
    dF = force_rhs(F, calcium, A, p.tau1_s, p.tau2_s, p.km)
    return np.concatenate([[w, acc], dF, [tc * w, L.viscous_Nms_per_rad * w * w]])


def main(argv=None):
    import casadi as ca

    from fesmsk.muscles.layer import MuscleLayer
    from fesmsk.numerics import rk4_step
    from fesmsk.sim import PlantStepper, SimulationOptions, simulate
    from fesmsk.units import RPM_TO_RAD_S

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=30.0, help="simulated time (default 30)")
    ap.add_argument("--no-controllers", action="store_true",
                    help="skip the per-controller 30 s runs")
    args = ap.parse_args(argv)
    if not args.no_controllers:
        controller_runs()

    t0 = time.perf_counter()
    plant = build()
    t_build = time.perf_counter() - t0
    ref = 35 * RPM_TO_RAD_S
    opts = SimulationOptions(args.seconds, initial_qdot=ref, reference_rad_s=ref)
    simulate(plant, controller(plant), SimulationOptions(0.2, initial_qdot=ref))  # warm
    t_run, tr = _best(lambda: simulate(plant, controller(plant), opts), repeats=2)
    print(f"BENCHMARK simulation plant compile_s={t_build:.2f}")
    print(f"BENCHMARK simulation run simulated_s={args.seconds:g} wall_s={t_run:.2f} "
          f"real_time_factor={t_run / args.seconds:.3f} (mean cadence "
          f"{tr.metrics['mean_rpm']:.1f} rpm, RMSE {tr.metrics['rmse_rpm']:.2f} rpm, "
          f"{len(tr.pulses.t_s)} pulse instants)")

    nm = len(plant.muscles)
    layer = MuscleLayer(plant.assembled, plant.spec.muscle_set, muscles=list(plant.muscles))
    data = plant.assembled.model.createData()
    rng = np.random.default_rng(0)
    x = np.zeros(plant.nx)
    x[0], x[1] = 1.0, 3.7
    x[2:2 + nm] = rng.uniform(20, 80, nm)
    e, c = rng.uniform(0, 2, nm), rng.uniform(0, 1, nm)
    A = np.full(nm, 4000.0)
    d = np.concatenate([e, c])
    acc_casadi = float(np.array(plant.ode(x, A, d, 0.0)).ravel()[1])
    acc_naive = float(naive_rhs(plant, layer, data, x, A, c)[1])
    rel = abs(acc_casadi - acc_naive) / abs(acc_naive)
    h = 5e-4

    def naive_substep():
        return rk4_step(lambda s, y: naive_rhs(plant, layer, data, y, A, c), 0.0, x, h)

    t_naive, _ = _best(lambda: [naive_substep() for _ in range(10)])
    t_naive /= 10
    stepper = PlantStepper(plant, h)
    sub = stepper._substep
    n_rep = 200
    t_sub, _ = _best(lambda: [sub(x, A, d, 0.0, h) for _ in range(n_rep)])
    t_sub /= n_rep
    chain = stepper._chain(10)
    s0 = ca.DM(np.arange(10) * h).T
    t_map, _ = _best(lambda: [chain(x, A, d, s0, h) for _ in range(n_rep // 10)])
    t_map /= n_rep
    print(f"crank acceleration naive {acc_naive:.6f} vs plant {acc_casadi:.6f} rad/s^2 "
          f"(relative difference {rel:.1e}; the plant holds A at the pulse, the naive the same)")
    print(f"per RK4 substep: naive numpy/Pinocchio {1e3 * t_naive:.3f} ms | CasADi substep "
          f"{1e3 * t_sub:.3f} ms ({t_naive / t_sub:.0f}x) | mapaccum(10) per substep "
          f"{1e3 * t_map:.3f} ms ({t_naive / t_map:.0f}x)")
    n_sub = args.seconds / opts.max_step_s
    print(f"naive real-time factor estimate {t_naive * n_sub / args.seconds:.2f} vs measured "
          f"{t_run / args.seconds:.3f}: speed-up {t_naive * n_sub / t_run:.0f}x")
    return 0


def _run(controller, reference=None, **kw):
    from fesmsk.studies.specs import CyclingRun, ReferenceSpec, SubjectSpec
    return CyclingRun(subject=SubjectSpec(height_m=1.80, mass_kg=75.0, sex="male"),
                      reference=reference or ReferenceSpec(profile="ramos2017"),
                      controller=controller, **kw)


def controller_specs():
    """(label, CyclingRun) of the benchmark's runs: 1.80 m / 75 kg male, Ramos 2017's 30 s
    protocol, the open loop, four Ramos presets and Rothe's RST on his encoder at 40 rpm."""
    from fesmsk.studies.specs import ControllerSpec, ReferenceSpec
    return (("open", _run(ControllerSpec(law="open", intensity=0.5))),
            ("qhg-pi", _run(ControllerSpec(preset="qhg-pi"))),
            ("qhg-pid", _run(ControllerSpec(preset="qhg-pid"))),
            ("qhg-pi-osc", _run(ControllerSpec(preset="qhg-pi-osc-crank"))),
            ("qhg-fuzzy", _run(ControllerSpec(preset="qhg-fuzzy"))),
            ("rst", _run(ControllerSpec(law="rst", sensor="rothe"),
                         ReferenceSpec(profile="constant", cadence_rpm=40.0), duration_s=30.0)))


OPENSIM_RUN_S = 15 * 60.0          # Ramos 2017: "One OpenSim cycling run took ~15 min"


def controller_runs():
    from fesmsk.sim import simulate

    for label, spec in controller_specs():
        t0 = time.perf_counter()
        plant, _, prog, opts, _ = spec.resolved().build()   # plant and program of the spec
        t_build = time.perf_counter() - t0
        t0 = time.perf_counter()
        tr = simulate(plant, prog, opts)
        t_run = time.perf_counter() - t0
        rmse = ", ".join(f"{x['rmse_rad_s']:.3f}" for x in tr.metrics["windows"])
        print(f"BENCHMARK simulation controller={label} simulated_s={opts.duration_s:g} "
              f"wall_s={t_run:.2f} build_s={t_build:.2f} target_10s="
              f"{'met' if t_run <= 10.0 else 'MISSED'} vs_opensim={OPENSIM_RUN_S / t_run:.0f}x "
              f"(RMSE {rmse} rad/s)", flush=True)


if __name__ == "__main__":
    raise SystemExit(main())
