"""The moment-arm table of a muscle set on a subject's scaled body (``fesmsk muscle
moment-arms``): MTU length and hip / knee moment arms (−∂l/∂q, m; positive = the muscle's
tension flexes the joint) per muscle on a hip × knee grid, ankle neutral."""

from __future__ import annotations

__all__ = ["HIP_GRID_DEG", "KNEE_GRID_DEG", "COLUMNS", "subject_geometry", "moment_arm_table"]

HIP_GRID_DEG = tuple(range(-10, 101, 10))
KNEE_GRID_DEG = tuple(range(0, 121, 10))
COLUMNS = ("muscle", "hip_deg", "knee_deg", "mtu_length_m", "moment_arm_hip_m",
           "moment_arm_knee_m")


def subject_geometry(height_m: float, mass_kg: float, sex: str, table: str = "deleva",
                     muscle_set: str = "gait10dof18musc", sides=("r",)):
    """The :class:`~fesmsk.muscles.geometry.MuscleGeometry` of ``muscle_set`` (a set under
    models/muscles/ or a file) on the scaled body of this subject (InputError naming a bad
    field)."""
    from fesmsk.anthropometry import Subject, segment_table  # noqa: PLC0415
    from fesmsk.body import build_urdf, load_body  # noqa: PLC0415
    from fesmsk.muscles.geometry import MuscleGeometry  # noqa: PLC0415
    from fesmsk.muscles.musclesets import load_muscle_set  # noqa: PLC0415

    subject = Subject(height_m=height_m, mass_kg=mass_kg, sex=sex, table=table)
    body = load_body(build_urdf(segment_table(subject)))
    ms = load_muscle_set(muscle_set)
    return MuscleGeometry(body, ms, ms.names(sides))


def moment_arm_table(geometry, side: str = "r") -> list[dict]:
    """Rows of the moment-arm CSV on the fixed hip x knee grid (ankle neutral)."""
    import numpy as np  # noqa: PLC0415

    hip, knee = np.meshgrid(np.array(HIP_GRID_DEG, float), np.array(KNEE_GRID_DEG, float),
                            indexing="ij")
    Q = geometry.q_from_angles(side, np.radians(hip.ravel()), np.radians(knee.ravel()), 0.0)
    L, R = geometry.lengths(Q), geometry.moment_arms(Q)
    ch = geometry.coordinates.index(f"hip_flexion_{side}")
    ck = geometry.coordinates.index(f"knee_flexion_{side}")
    rows = []
    for i, m in enumerate(geometry.names):
        for n in range(len(Q)):
            rows.append({"muscle": m, "hip_deg": int(hip.ravel()[n]),
                         "knee_deg": int(knee.ravel()[n]), "mtu_length_m": float(L[n, i]),
                         "moment_arm_hip_m": float(R[n, i, ch]) + 0.0,   # no "-0"
                         "moment_arm_knee_m": float(R[n, i, ck]) + 0.0})
    return rows
