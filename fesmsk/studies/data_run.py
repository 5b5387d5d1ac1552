"""A :class:`~fesmsk.studies.specs.DataSynthesis` run: virtual subjects in memory, written as
fesmsk-isometric folders with truth.json (and spec.json beside them)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["SynthesisResult", "run_synthesis"]


@dataclass
class SynthesisResult:
    spec: object
    subjects: list
    paths: tuple = field(default_factory=tuple)

    def write(self, out) -> Path:
        from fesmsk.io.specs import SPEC_FILE, write_spec  # noqa: PLC0415
        from fesmsk.ocp.identification.synthetic import write_subjects  # noqa: PLC0415
        out = Path(out)
        self.paths = tuple(write_subjects(out, self.subjects))
        write_spec(out / SPEC_FILE, self.spec)
        return out


def run_synthesis(spec) -> SynthesisResult:
    from fesmsk.ocp.identification.synthetic import synthetic_subjects  # noqa: PLC0415
    return SynthesisResult(spec, synthetic_subjects(spec.subjects, spec.seed, spec.noise_Nm,
                                                    protocol=spec.protocol))
