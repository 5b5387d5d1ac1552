"""The power and pulse-width bands of a closed-loop run's draws (studies.uncertainty).

References: with a zero covariance every draw is the identified subject, so each band equals
the nominal run's trace exactly; the windowed power from the work state equals the trapezoid
mean of the instantaneous muscle power output (an independent reading of the same run)."""

import copy
import json

import numpy as np
import pytest

from fesmsk.studies.specs import (ControllerSpec, CyclingRun, IdentifiedSubject, ReferenceSpec,
                                  SubjectSpec)
from fesmsk.studies.uncertainty import POWER_WINDOW_S, applied_widths_us, windowed_power


def test_zero_covariance_power_and_width_bands_are_the_nominal_run(identified):
    doc = copy.deepcopy(json.loads(identified[1].read_text()))
    for rec in doc["muscles"].values():
        rec["covariance"]["matrix"] = np.zeros_like(rec["covariance"]["matrix"]).tolist()
    run = CyclingRun(subject=SubjectSpec(identified=IdentifiedSubject(doc, "zero")),
                     reference=ReferenceSpec(profile="constant", cadence_rpm=25.0),
                     controller=ControllerSpec(law="pi"), duration_s=1.5,
                     uncertainty_draws=2, uncertainty_seed=1)
    res = run.run(workers=0)
    u, tr = res.uncertainty, res.trajectory
    t = u["t_s"]
    nominal_p = windowed_power(tr, t)
    for q in range(3):
        np.testing.assert_array_equal(u["power_band"][q], nominal_p)
    widths = applied_widths_us(tr, t)
    assert set(widths) == set(tr.muscles) and any(np.max(w) > 0 for w in widths.values())
    for m, w in widths.items():
        for q in range(3):
            np.testing.assert_array_equal(u["pulse_width_band_us"][m][q], w)
    # the work state's Δwork/Δt against the trapezoid mean of the power output
    p = tr.outputs["power_muscles_W"]
    for t1 in (0.75, 1.0, 1.5):
        k = (tr.t_s >= t1 - POWER_WINDOW_S - 1e-9) & (tr.t_s <= t1 + 1e-9)
        ref = np.trapezoid(p[k], tr.t_s[k]) / POWER_WINDOW_S
        assert windowed_power(tr, [t1])[0] == pytest.approx(ref, rel=2e-2, abs=1e-3)
    assert np.isnan(windowed_power(tr, [0.2])[0])
