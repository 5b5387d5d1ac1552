"""Virtual subjects with known muscle parameters, measured by the Coelho-Magalhães 2025 protocol.

Protocol (Coelho-Magalhães 2025, "Measurements for parameter identification"), per subject
and stimulated leg:

* pulse-width series: quadriceps, crank locked at 0 (right crank up), 500–1200 µs in 50 µs
  steps, 50 mA, 35 Hz, 500 ms trains;
* knee-angle series: knee flexion 70–120° in 10° steps, two contractions each, 800 µs,
  50 mA, 35 Hz, 500 ms, for the quadriceps (extension) and the hamstrings (flexion); the
  crank is locked at the angle giving that knee flexion on the knee-extension half cycle;
* frequency extension (protocol ``coelho2025+frequency``, not in Coelho 2025; it is what
  identifies K_m, docs/identification.md §7): both muscles, 20 Hz and 50 Hz trains at knee
  80–110°, see :data:`FREQUENCY_SERIES` (own random stream: the other trials are unchanged);
* isokinetic extension (not in Coelho 2025; for the Anderson torque-velocity factor):
  quadriceps at 15/30/45/60 rpm crank cadence, see :data:`ISOKINETIC`;
* torque measured at the crank at 50 Hz (sample clock not synchronised with the
  stimulator: random phase per trial), with a per-trial offset U(−0.5, 0.5) N·m (power-meter
  zero and passive leg weight) and white noise (σ = ``noise_Nm``, default 0.05 N·m, 0.5 % of
  a 10 N·m contraction; with 0.1 N·m K_m is identified only to about ±20 %, see
  docs/identification.md).

Muscle force comes from :func:`fesmsk.muscles.activation.ding2007.simulate` (event-driven,
0.5 ms RK4 steps: independent of the identification's transcription) with R0 = 5, τc = 11 ms,
p_d0/p_dt the Ding 2007 averages (Coelho 2025 fixed values) and the angle-dependent scale
a(θ) = a_max cos(π(θ − θ0)/Δθ), i.e. the Anderson 2007 torque-angle shape, so the Anderson
generator of each muscle also has a known truth: θ0, Δθ, and T_MAX = r · a_max · max_t F₁(t)
with F₁ the force per unit a of the protocol train (F is linear in a).

Truth spread (uniform): τ1 = 60.6 ms × [0.75, 1.25]; K_m = 0.137 × [0.75, 1.25]; τ2 in
[20, 80] ms — around Ding 2003's 60 ms rather than Ding 2007's 1 ms, because a 1 ms τ2 changes
the force time constant τ1 + τ2 s by < 2 % and is not identifiable from 50 Hz crank torque
(docs/identification.md shows this); a_max: quadriceps [3500, 6000] N/s, hamstrings
[2000, 4000] N/s. Anthropometry: Winter (2009) thigh 0.245 H and knee→pedal 0.285 H.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from fesmsk.errors import check_choice, check_range
from fesmsk.io.atomic import write_json
from fesmsk.io.isometric import ErgometerSetup, Stimulator, SubjectMeta, Trial, write_subject
from fesmsk.muscles.activation import ding2007 as d7
from fesmsk.muscles.activation.pulses import pulse_train
from fesmsk.ocp.identification.torque_map import KNEE_MOMENT_ARMS_M, crank_angle_for_knee, \
    knee_kinematics

PROTOCOL = {
    "frequency_hz": 35.0, "train_s": 0.5, "amplitude_mA": 50.0, "pulse_width_us": 800.0,
    "pulse_width_series_us": tuple(range(500, 1201, 50)), "knee_deg": (70, 80, 90, 100, 110, 120),
    "contractions": 2, "sample_rate_hz": 50.0, "record_s": 1.6, "train_start_s": 0.3,
}
CRANK_LENGTH_M = 0.20
MUSCLES = {"quadriceps": {"channel": 1, "a_max": (3500.0, 6000.0), "theta0_deg": (88.0, 102.0)},
           "hamstrings": {"channel": 2, "a_max": (2000.0, 4000.0), "theta0_deg": (80.0, 95.0)}}


def _seat_for_midrange(thigh, leg, seat_y, trunk, target_mid_deg=95.0):
    """seat_x_m putting the middle of the cycle's knee-flexion range at ``target_mid_deg``."""
    from fesmsk.ergometers.cycle import leg_kinematics  # noqa: PLC0415
    phi = np.linspace(0, 2 * np.pi, 361)

    def mid(sx):
        k = np.degrees(leg_kinematics(phi, thigh, leg, CRANK_LENGTH_M, sx, seat_y, trunk)
                       .knee_flexion)
        return 0.5 * (np.nanmin(k) + np.nanmax(k)) - target_mid_deg

    lo, hi = 0.3 * (thigh + leg), 0.95 * (thigh + leg) - CRANK_LENGTH_M
    for _ in range(60):  # bisection: knee flexion decreases as the crank moves away
        m = 0.5 * (lo + hi)
        lo, hi = (m, hi) if mid(m) > 0 else (lo, m)
    return 0.5 * (lo + hi)


def anderson_truth(p: d7.Ding2007Params, a_max, theta0, dtheta, r_m):
    """(T_MAX, F₁ peak): the Anderson generator implied by a Ding muscle under the protocol."""
    tp = pulse_train(PROTOCOL["frequency_hz"], PROTOCOL["train_s"])
    tr = d7.simulate(tp, np.full(tp.size, PROTOCOL["pulse_width_us"] * 1e-6), 1.0,
                     dataclasses.replace(p, a_scale_N_per_s=1.0), max_step_s=5e-4)
    f1 = float(np.max(tr.force_N))
    return r_m * a_max * f1, f1


def make_subject(rng: np.random.Generator, subject_id: str, noise_Nm: float = 0.05,
                 knee_deg=None, contractions: int | None = None, muscles=None,
                 pulse_width_series: bool = True, iso_rng: np.random.Generator | None = None,
                 freq_rng: np.random.Generator | None = None, frequency=None,
                 height_m: float | None = None, mass_kg: float | None = None,
                 sex: str | None = None):
    """(SubjectMeta, trials, truth dict) of one virtual subject drawn from ``rng``.

    ``knee_deg``, ``contractions``, ``muscles`` and ``pulse_width_series`` shrink the
    protocol (small test subjects); the defaults are the full Coelho 2025 protocol.
    ``iso_rng`` (a separate stream, so the isometric data do not depend on it) adds the
    quadriceps isokinetic trials of :func:`isokinetic_trials`. ``height_m``, ``mass_kg``,
    ``sex``: the subject's (a population model's draw); the defaults draw H ~ U(1.60, 1.90) m,
    BMI ~ U(20, 27) and the sex 50/50 (drawn in any case, so the rest of the stream is the same).
    """
    H = float(rng.uniform(1.60, 1.90))
    mass = float(rng.uniform(20.0, 27.0) * H * H)
    sex_drawn = str(rng.choice(["male", "female"]))
    H = H if height_m is None else float(height_m)
    mass = mass if mass_kg is None else float(mass_kg)
    sex = sex_drawn if sex is None else str(sex)
    thigh, leg = 0.245 * H, 0.285 * H
    seat_y, trunk = float(rng.uniform(0.0, 0.15)), float(rng.uniform(1.1, 1.3))
    seat_x = _seat_for_midrange(thigh, leg, seat_y, trunk)
    meta = SubjectMeta(subject_id=subject_id, height_m=round(H, 4), mass_kg=round(mass, 2),
                       sex=sex, leg="right", knee_range_deg=(70.0, 120.0),
                       ergometer=ErgometerSetup(round(seat_x, 5), round(seat_y, 5),
                                                CRANK_LENGTH_M, round(trunk, 5)),
                       stimulator=Stimulator(50.0, 1200.0, 150.0),
                       thigh_m=round(thigh, 5), leg_m=round(leg, 5),
                       notes="synthetic subject (fesmsk data synth); truth in truth.json")
    P = dict(PROTOCOL)
    if knee_deg is not None:
        P["knee_deg"] = tuple(knee_deg)
    if contractions is not None:
        P["contractions"] = int(contractions)
    tp0 = pulse_train(P["frequency_hz"], P["train_s"])
    truth = {"subject_id": subject_id, "noise_Nm": noise_Nm, "model": "ding2007 (Coelho 2025: "
             "R0 = 5, tauc = 11 ms)", "muscles": {}, "offsets_Nm": {}}
    trials = []

    def record(tid, muscle, protocol, contraction, knee_deg, crank, pw_us, params, knee_for_a,
               frequency_hz=None, rng=rng):
        phase = float(rng.uniform(0.0, 1.0 / P["sample_rate_hz"]))
        ts = phase + np.arange(int(P["record_s"] * P["sample_rate_hz"])) / P["sample_rate_hz"]
        tp = P["train_start_s"] + (tp0 if frequency_hz is None
                                   else pulse_train(frequency_hz, P["train_s"]))
        pw = np.full(tp.size, pw_us * 1e-6)
        sim = d7.simulate(tp, pw, float(ts[-1]), params, knee_rad=knee_for_a,
                          max_step_s=5e-4, t_eval_s=ts)
        F = np.interp(ts, sim.t, sim.force_N)
        _, jac = knee_kinematics(meta, crank, "right")
        sign, r = KNEE_MOMENT_ARMS_M[muscle]
        off = float(rng.uniform(-0.5, 0.5))
        y = jac * sign * r * F + off + noise_Nm * rng.standard_normal(ts.size)
        truth["offsets_Nm"][tid] = off
        trials.append(Trial(tid, muscle, MUSCLES[muscle]["channel"], "right", protocol,
                            contraction, math.radians(knee_deg) if knee_deg is not None
                            else math.nan, math.nan, crank, "crank", P["sample_rate_hz"], tp,
                            pw, np.full(tp.size, P["amplitude_mA"] * 1e-3), ts, y))

    for muscle, spec in MUSCLES.items():
        if muscles is not None and muscle not in muscles:
            continue
        tau1 = 0.060601 * rng.uniform(0.75, 1.25)
        tau2 = float(rng.uniform(0.02, 0.08))
        km = 0.137 * rng.uniform(0.75, 1.25)
        a_max = float(rng.uniform(*spec["a_max"]))
        th0 = math.radians(rng.uniform(*spec["theta0_deg"]))
        dth = math.radians(rng.uniform(150.0, 220.0))
        base = dataclasses.replace(d7.COELHO2025, tau1_s=float(tau1), tau2_s=tau2, km=float(km))
        r_m = KNEE_MOMENT_ARMS_M[muscle][1]
        t_max, f1 = anderson_truth(base, a_max, th0, dth, r_m)

        def a_true(theta, a_max=a_max, th0=th0, dth=dth):
            return a_max * math.cos(math.pi * (theta - th0) / dth)

        truth["muscles"][muscle] = {
            "tau1_s": base.tau1_s, "tau2_s": base.tau2_s, "km": base.km,
            "a_max_N_per_s": a_max, "a_of_theta": "a_max*cos(pi*(theta-theta0)/delta_theta)",
            "a_N_per_s_at_knee_deg": {str(k): a_true(math.radians(k)) for k in P["knee_deg"]},
            "anderson": {"T_MAX_Nm": t_max, "theta0_deg": math.degrees(th0),
                         "delta_theta_deg": math.degrees(dth)},
            "moment_arm_m": r_m, "peak_force_per_unit_a_s": f1,
            "pd0_s": base.pd0_s, "pdt_s": base.pdt_s, "tauc_s": base.tauc_s, "r0": base.r0}
        tag = muscle[0].upper()
        if muscle == "quadriceps" and pulse_width_series:
            knee0, _ = knee_kinematics(meta, 0.0, "right")
            for pw_us in P["pulse_width_series_us"]:
                params = dataclasses.replace(base, a_scale_N_per_s=a_true(knee0))
                record(f"{tag}PW{pw_us:04d}", muscle, "pulse_width_series",
                       P["pulse_width_series_us"].index(pw_us) + 1, None, 0.0, pw_us, params,
                       None)
        for kd in P["knee_deg"]:
            crank = crank_angle_for_knee(meta, math.radians(kd), "right", extending=True)
            params = dataclasses.replace(base, a_scale_N_per_s=a_true(math.radians(kd)))
            for c in range(1, P["contractions"] + 1):
                record(f"{tag}{kd:03d}-{c}", muscle, "knee_angle", c, kd, crank,
                       P["pulse_width_us"], params, None)
        if freq_rng is not None:
            F = dict(FREQUENCY_SERIES, **(frequency or {}))
            n = 0
            for kd in F["knee_deg"]:
                crank = crank_angle_for_knee(meta, math.radians(kd), "right", extending=True)
                params = dataclasses.replace(base, a_scale_N_per_s=a_true(math.radians(kd)))
                for f_hz in F["frequency_hz"]:
                    n += 1
                    record(f"{tag}F{int(f_hz):02d}-{kd:03d}", muscle, "frequency_series", n, kd,
                           crank, P["pulse_width_us"], params, None, f_hz, freq_rng)
        if muscle == "quadriceps" and iso_rng is not None:
            trials += isokinetic_trials(iso_rng, meta, muscle, base, a_true, noise_Nm, truth)
    return meta, trials, truth


#: frequency extension (protocol ``coelho2025+frequency``; not in Coelho 2025): at these knee
#: angles, each muscle also gets 500 ms, 800 µs, 50 mA trains at these frequencies besides the
#: 35 Hz knee-angle contractions. K_m sets how the force level depends on the calcium level,
#: i.e. on the frequency (Ding 2003's 20/50 Hz design), so trains at one angle (same a(θ))
#: but different frequencies pin K_m down; a pulse-width series does not (F is linear in A).
FREQUENCY_SERIES = {"frequency_hz": (20.0, 50.0), "knee_deg": (80, 90, 100, 110)}


#: isokinetic protocol (an extension of Coelho 2025, for the Anderson torque-velocity factor):
#: motor-driven crank at these cadences, a 300 ms, 35 Hz, 800 µs train starting when the knee
#: passes 115° on the extension half cycle; torque at 50 Hz for 1.2 s
ISOKINETIC = {"cadence_rpm": (15.0, 30.0, 45.0, 60.0), "train_s": 0.3, "start_knee_deg": 115.0,
              "lead_s": 0.3, "record_s": 1.2}


def isokinetic_trials(rng, meta, muscle, base, a_true, noise_Nm, truth):
    """Isokinetic trials of one muscle: Ding force with a(θ(t)) times A_TV at the knee's speed.

    The crank turns at a constant ω_c, so θ(t) = θ_knee(φ0 + ω_c t) and the muscle's shortening
    velocity is ω_s = s J_k ω_c (s = −1 extensor). Force: Ding 2007 with a = a(θ(t)), solved
    by the event-driven integrator with time as an extra state; the Anderson factor
    A_TV(ω_s; ω1, ω2) (Jafari eq. 2, ``anderson_torque_velocity``) scales the force output.
    Crank torque = J_k s r A_TV F + offset + noise (no passive or inertial torque).
    """
    from fesmsk.muscles.activation.hybrid import PulsedSystem, integrate  # noqa: PLC0415
    from fesmsk.muscles.curves import anderson_torque_velocity  # noqa: PLC0415

    w1, w2 = float(rng.uniform(1.3, 1.7)), float(rng.uniform(3.4, 4.2))
    truth["muscles"][muscle]["anderson"].update({"omega1_rad_per_s": w1, "omega2_rad_per_s": w2})
    sign, r = KNEE_MOMENT_ARMS_M[muscle]
    I = ISOKINETIC
    phi_start = crank_angle_for_knee(meta, math.radians(I["start_knee_deg"]), "right", True)
    tp = I["lead_s"] + pulse_train(35.0, I["train_s"])
    pw = np.full(tp.size, 800e-6)
    g = np.asarray(d7.pulse_amplitude(pw, base, a_scale=1.0))
    out = []
    for rpm in I["cadence_rpm"]:
        wc = 2.0 * math.pi * rpm / 60.0
        phi0 = phi_start - wc * I["lead_s"]
        system = PulsedSystem(
            name="ding2007-isokinetic", slow_names=("F_N", "t_s"), y0=np.zeros(2),
            rhs=lambda y, c, k, wc=wc, phi0=phi0: np.array([d7.force_rhs(
                y[0], c, (a_true(knee_kinematics(meta, phi0 + wc * y[1], "right")[0])
                          * g[k] if k >= 0 else 0.0), base.tau1_s, base.tau2_s, base.km), 1.0]),
            r0=lambda y: base.r0, tauc_s=base.tauc_s)
        phase = float(rng.uniform(0.0, 0.02))
        ts = phase + np.arange(int(I["record_s"] * 50.0)) / 50.0
        sim = integrate(system, tp, float(ts[-1]), max_step_s=5e-4, t_eval_s=ts)
        F = np.interp(ts, sim.t, sim.force_N if sim.force_N is not None else sim.states["F_N"])
        _, jac = knee_kinematics(meta, phi0 + wc * ts, "right")
        atv = anderson_torque_velocity(sign * jac * wc, w1, w2)
        off = float(rng.uniform(-0.5, 0.5))
        y = jac * sign * r * atv * F + off + noise_Nm * rng.standard_normal(ts.size)
        tid = f"{muscle[0].upper()}ISO{int(rpm):03d}"
        truth["offsets_Nm"][tid] = off
        out.append(Trial(tid, muscle, MUSCLES[muscle]["channel"], "right", "isokinetic", 1,
                         math.nan, math.nan, phi0, "crank", 50.0, tp, pw,
                         np.full(tp.size, 0.05), ts, y, crank_velocity_rad_s=wc))
    return out


#: measurement protocols of :func:`synthesize` (``fesmsk data synth --protocol``)
PROTOCOLS = ("coelho2025", "coelho2025+frequency")


def synthetic_subjects(n_subjects: int, seed: int, noise_Nm: float = 0.05, prefix: str = "S",
                       protocol: str = "coelho2025", **options) -> list[tuple]:
    """``n_subjects`` virtual subjects in memory: (subject id, meta, trials, truth) each.

    ``protocol``: ``coelho2025`` (default) or ``coelho2025+frequency``, which adds the
    :data:`FREQUENCY_SERIES` trains (both muscles) from a separate random stream per subject,
    so every other trial is identical to the ``coelho2025`` one. ``options``: the shrinking
    options of :func:`make_subject`, ``frequency`` (overrides of :data:`FREQUENCY_SERIES`) and
    ``isokinetic`` (default True: add the quadriceps isokinetic trials, own random stream).
    """
    n = int(check_range("subjects", n_subjects, 1, 10000))
    check_range("noise_Nm", noise_Nm, 0.0, 10.0, "N·m")
    check_choice("protocol", protocol, PROTOCOLS)
    rng = np.random.default_rng(int(seed))
    isokinetic = options.pop("isokinetic", True)
    out = []
    for i in range(n):
        sid = f"{prefix}{i + 1:03d}"
        iso = np.random.default_rng([int(seed), i, 7]) if isokinetic else None
        freq = (np.random.default_rng([int(seed), i, 11]) if protocol == "coelho2025+frequency"
                else None)
        meta, trials, truth = make_subject(rng, sid, noise_Nm, iso_rng=iso, freq_rng=freq,
                                           **options)
        truth["seed"] = int(seed)
        truth["protocol"] = protocol
        out.append((sid, meta, trials, truth))
    return out


def write_subjects(out_dir: str | Path, subjects) -> list[Path]:
    """Write :func:`synthetic_subjects`' subjects as folders with truth.json under ``out_dir``."""
    out = []
    for sid, meta, trials, truth in subjects:
        folder = write_subject(Path(out_dir) / sid, meta, trials)
        write_json(folder / "truth.json", truth)
        out.append(folder)
    return out


def synthesize(out_dir: str | Path, n_subjects: int, seed: int, noise_Nm: float = 0.05,
               prefix: str = "S", protocol: str = "coelho2025", **options) -> list[Path]:
    """Write ``n_subjects`` virtual subjects (folders ``S001``...) with truth.json under
    ``out_dir`` (:func:`synthetic_subjects`, :func:`write_subjects`)."""
    return write_subjects(out_dir, synthetic_subjects(n_subjects, seed, noise_Nm, prefix,
                                                      protocol, **options))


def truth_as_identification(params: dict, truth: dict) -> dict:
    """An identification document (``params.json`` format) carrying a synthetic subject's
    *truth* instead of its estimates: ``params`` is the subject's identification result
    (its layout, fixed values and body), ``truth`` its truth.json. τ1, τ2, K_m are the true
    values, a(θ) the true a_max cos(π(θ − θ0)/Δθ) at the result's knee angles with the
    interpolating polynomial in knee rad refitted through them (the degree of the result's),
    delay and drift 0. The plant built from it is the subject the data came from, e.g. the
    plant under a controller whose model is the identified ``params`` (docs/control.md)."""
    import copy  # noqa: PLC0415

    doc = copy.deepcopy(params)
    doc["provenance"] = {**(doc.get("provenance") or {}),
                         "truth_of": params.get("subject_id", ""),
                         "note": "synthetic truth in identification format "
                                 "(fesmsk.ocp.identification.synthetic.truth_as_identification)"}
    for group, rec in doc["muscles"].items():
        tru = truth["muscles"][group]
        par = rec["parameters"]
        for name in ("tau1_s", "tau2_s", "km"):
            par[name] = {**par[name], "estimate": float(tru[name])}
            par[name].pop("ci95", None)
        for name in ("delay_s", "drift_per_s"):
            if name in par:
                par[name] = {**par[name], "estimate": 0.0}
        at = rec["a_theta"]
        knees = np.asarray(at["knee_deg"], float)
        table = {float(k): float(v) for k, v in tru["a_N_per_s_at_knee_deg"].items()}
        a_true = np.array([table[min(table, key=lambda k, q=q: abs(k - q))] for q in knees])
        deg = len(at["poly_N_per_s"]) - 1
        poly = np.polynomial.polynomial.polyfit(np.radians(knees), a_true, deg)
        at.update(estimate_N_per_s=a_true.tolist(), poly_N_per_s=poly.tolist(),
                  poly_at_knee_deg_N_per_s=np.polynomial.polynomial.polyval(
                      np.radians(knees), poly).tolist())
        at.pop("poly_ci95_halfwidth_N_per_s", None)
        at.pop("se_N_per_s", None)
    return doc
