"""Model-predictive stimulation: receding-horizon optimal control on the compiled plant.

- :mod:`.model` — the OCP's multiple-shooting pulse interval, compiled with its Jacobian;
- :mod:`.horizon` — the receding-horizon problem, Gauss–Newton SQP on a condensed QP
  (real-time iteration or full solve);
- :mod:`.observer` — the EKF of forces, crank and load from the pulses and the crank sensor;
- :mod:`.program` — the FES-cycling :class:`NMPCProgram` (a
  :class:`~fesmsk.control.stimulation.StimulationController`);
- :mod:`.rowing` — the FES-rowing :class:`~.rowing.RowingNMPCProgram` (tracks the stroke
  OCP's seat trajectory; the arm pull as known input).

The controller uses the predictive OCP's transcription (``fesmsk.ocp.predictive``); the OCP
does not import it, and the simulator sees only the controller interface.
"""

from fesmsk.control.nmpc.horizon import LeastSquaresCost, RecedingHorizon, condense
from fesmsk.control.nmpc.model import IntervalModel
from fesmsk.control.nmpc.observer import CoordinateEKF, CrankEKF, ObserverTuning
from fesmsk.control.nmpc.program import (NMPC_MODES, NMPC_PRESETS, NMPCOptions, NMPCProgram,
                                        preset_for)

__all__ = ["IntervalModel", "LeastSquaresCost", "RecedingHorizon", "condense", "CoordinateEKF",
           "CrankEKF",
           "ObserverTuning", "NMPCOptions", "NMPCProgram", "NMPC_MODES", "NMPC_PRESETS",
           "preset_for"]
