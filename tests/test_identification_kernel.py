"""The single-shooting fold kernel of the identification, against independent references.

References: the activation area's event-driven simulator (``ding2007.simulate``, 20 µs RK4
steps, a different integrator and code path) for the predicted force, with and without a
delay; central finite differences of the kernel's own residuals for its forward
sensitivities (∂r/∂p) and for its second-order sensitivities (∇²‖r‖²); the multiple-shooting
transcription (:mod:`fesmsk.ocp.identification.transcription`, force nodes as decision
variables, a different NLP) for the optimum of the same estimation problem
(tests/test_identification_transcription.py, with the other two transcriptions).
"""

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from fesmsk.muscles.activation import ding2007 as d7
from fesmsk.ocp.identification import kernel as K
from fesmsk.ocp.identification import transcription as tr


def _train(t0=0.3, n=17, pw=800e-6, t_end=1.6, phase=0.007, rate_hz=50.0, freq_hz=35.0):
    tp = t0 + np.arange(n) / freq_hz
    ts = phase + np.arange(int(t_end * rate_hz)) / rate_hz
    return SimpleNamespace(trial_id="x", pulse_times_s=tp, pulse_widths_s=np.full(n, pw),
                           time_s=ts, torque_Nm=np.zeros_like(ts))


@pytest.mark.parametrize("freq_hz,rate_hz,delay_s", [(35.0, 50.0, 0.0), (20.0, 50.0, 0.015),
                                                     (35.0, 10.0, 0.0), (50.0, 200.0, 0.03)])
def test_kernel_force_equals_the_event_driven_reference(freq_hz, rate_hz, delay_s):
    # trains at 20-50 Hz, samples at 10-200 Hz (10 Hz: steps split by fixed nodes), delays
    p = dataclasses.replace(d7.COELHO2025, tau1_s=0.06, tau2_s=0.03, km=0.2)
    trial = _train(freq_hz=freq_hz, rate_hz=rate_hz, n=int(0.5 * freq_hz))
    t_force = trial.time_s - delay_s            # the torque at t is the force at t − d
    ref = d7.simulate(trial.pulse_times_s, trial.pulse_widths_s, trial.time_s[-1], p,
                      max_step_s=2e-5, t_eval_s=t_force[t_force >= 0])
    F_ref = np.concatenate([np.zeros(int(np.sum(t_force < 0))),
                            np.interp(t_force[t_force >= 0], ref.t, ref.force_N)])
    grid = tr.make_grid(trial, 1.0, 1.5, p, delay_s)
    F = K.predict_numeric(grid, p.tau1_s, p.tau2_s, p.km, p.a_scale_N_per_s, 0.0,
                          tauc_s=p.tauc_s)
    # RK4 with <= 4.8 ms substeps: within 0.15 % of the peak (the old transcription's bound,
    # tests/test_identification_transcription.py)
    assert np.max(np.abs(F - F_ref)) < 1.5e-3 * F_ref.max()


def _problem_grids(delay_s=0.0):
    grids = []
    for j, (pw, ph) in enumerate([(800e-6, 0.004), (600e-6, 0.011), (700e-6, 0.017)]):
        trial = _train(pw=pw, phase=ph)
        trial.torque_Nm = 0.1 * np.sin(np.arange(trial.time_s.size) * 0.3 + j)
        trial.trial_id = f"c{j}"
        grids.append(tr.make_grid(trial, -0.02, 1.3 + 0.3 * j, d7.COELHO2025, delay_s))
    return grids


def test_kernel_sensitivities_equal_finite_differences():
    g = _problem_grids(0.012)[1]
    lay = K.layout(g)
    n = K.padded(lay.n_steps)
    D = K.pad(lay, n)
    f = K.folds(n, tr.N_SUB_DEFAULT, 0.011)
    p = np.array([0.06, 0.03, 0.2, 4000.0, 0.3, 0.002])     # δ = 2 ms off the reference
    r0, J = (np.asarray(v) for v in f["J"](p, D, g.gain_m))
    r_again, J_again, H = (np.asarray(v) for v in f["H"](p, D, g.gain_m))
    assert np.allclose(r0, np.asarray(f["r"](p, D, g.gain_m)), rtol=0, atol=1e-14)
    assert np.allclose(J_again, J, rtol=0, atol=1e-14)
    steps = np.array([1e-6, 1e-6, 1e-6, 1e-2, 1e-6, 1e-7])
    J_fd = np.zeros_like(J)
    grad_fd = np.zeros((6, 6))
    for i in range(6):
        e = np.zeros(6)
        e[i] = steps[i]
        rp, Jp = (np.asarray(v) for v in f["J"](p + e, D, g.gain_m))
        rm, Jm = (np.asarray(v) for v in f["J"](p - e, D, g.gain_m))
        J_fd[:, i] = ((rp - rm) / (2 * steps[i])).ravel()
        # ∇‖r‖² = 2 Jᵀ r; its finite difference is the Hessian's column i
        grad_fd[:, i] = (2 * Jp.T @ rp - 2 * Jm.T @ rm).ravel() / (2 * steps[i])
    scale = np.maximum(np.abs(J).max(axis=0), 1e-12)
    assert np.max(np.abs(J - J_fd) / scale) < 1e-6
    assert np.allclose(H, H.T, rtol=0, atol=1e-9 * np.abs(H).max())
    assert np.max(np.abs(H - grad_fd)) < 1e-5 * np.abs(H).max()


def test_residual_model_hessian_equals_finite_differences_of_its_gradient():
    # θ -> p is bilinear (a drift factor a (1 + β ds)): the curvature term of the chain rule
    grids = _problem_grids(0.01)
    ds = np.array([0.0, 40.0, 80.0])

    def param_of(j, th):
        return th[0], th[1], th[2], th[3] * (1 + th[4] * ds[j]), th[5 + j], th[8]

    m = K.ResidualModel(grids, 9, param_of, tr.N_SUB_DEFAULT, 0.011)
    th = np.array([0.06, 0.03, 0.2, 4000.0, 1e-3, 0.1, -0.1, 0.2, 0.011])
    H = m.hessian(th)
    steps = np.array([1e-6, 1e-6, 1e-6, 1e-2, 1e-7, 1e-6, 1e-6, 1e-6, 1e-7])
    H_fd = np.zeros_like(H)
    for i in range(th.size):
        e = np.zeros(th.size)
        e[i] = steps[i]
        rp, Jp = m.residuals_jacobian(th + e)
        rm, Jm = m.residuals_jacobian(th - e)
        H_fd[:, i] = (2 * Jp.T @ rp - 2 * Jm.T @ rm) / (2 * steps[i])
    # relative to each entry's row/column scale (θ spans 1e-3 .. 4e3)
    s = np.sqrt(np.outer(np.abs(np.diag(H)), np.abs(np.diag(H))))
    assert np.max(np.abs(H - H_fd) / s) < 1e-5


def test_a_ctrl_c_inside_an_ipopt_callback_interrupts_the_fit():
    """A KeyboardInterrupt raised while IPOPT is in one of the kernel's Python callbacks must
    not be swallowed as an evaluation error (CasADi's behaviour): the fit stops at once and
    the interrupt reaches the caller (the identify command's Ctrl-C and grace alarm rely on
    it). Run in a subprocess: the SIGINT goes to that process only."""
    import subprocess
    import sys
    code = """
import os, signal, threading, time
from fesmsk._paths import models_dir
from fesmsk.io.isometric import load_subject
from fesmsk.ocp.identification import identify_subject
data = load_subject(models_dir() / "example_data" / "S001")
threading.Thread(target=lambda: (time.sleep(1.0), os.kill(os.getpid(), signal.SIGINT)),
                 daemon=True).start()
t0 = time.perf_counter()
try:
    identify_subject(data)
    print("FINISHED", time.perf_counter() - t0)
except KeyboardInterrupt:
    print("INTERRUPTED", time.perf_counter() - t0)
"""
    from _signals import from_a_terminal
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120, env={**__import__("os").environ, "FESMSK_CODEGEN": "off"},
                       preexec_fn=from_a_terminal)
    word, secs = r.stdout.split()[-2:]
    assert word == "INTERRUPTED" and float(secs) < 3.0, r.stdout + r.stderr[-2000:]
