"""The visual geometry of an assembled fesmsk model in an OpenSim model (.osim).

fesmsk's visual model (Pinocchio ``GeometryModel``) holds the example-robot-data human meshes
(STL, scaled per segment) and the ergometer's primitives (boxes, cylinders). Each visual
becomes a ``PhysicalOffsetFrame`` in the ``components`` of the body that carries it, at the
visual's placement in that body's frame, with one attached geometry: a ``Mesh`` (the STL
copied into ``Geometry/`` beside the .osim, where OpenSim looks for it, and the same scale
factors), a ``Brick`` (half lengths) or a ``Cylinder`` (radius, half height; OpenSim's axis
is the frame's y, fcl's is z, so the frame is turned by +90° about x). Colours are kept.

``body_of(geometry_object)`` gives the OpenSim body that carries a visual and the placement
of the visual's Pinocchio joint frame in that body's frame (identity for the exporters' bodies, whose frames *are* the joint
frames; the pelvis for the universe's visuals, which are fixed in the seat's frame).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

__all__ = ["add_visuals", "copy_meshes", "GEOMETRY_DIR"]

#: the folder beside the .osim that OpenSim searches for mesh files
GEOMETRY_DIR = "Geometry"

_Y_TO_Z = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])   # Rx(+90°)


def _offset_frame(body_el, name, placement, sub, f, xyz):
    comps = body_el.find("components")
    if comps is None:
        comps = sub(body_el, "components")
    fr = sub(comps, "PhysicalOffsetFrame", name=name)
    sub(fr, "socket_parent", "..")
    sub(fr, "translation", f(placement.translation))
    sub(fr, "orientation", f(xyz(placement.rotation)))
    return fr


def add_visuals(carriers: dict, visual_model, body_of, sub, f, xyz) -> list[str]:
    """Attach every visual of ``visual_model`` to its OpenSim frame (``carriers``: {name:
    the ``Body`` or ``Ground`` element}; see the module doc); ``sub``/``f``/``xyz`` are the
    exporter's element, number and orientation writers. The mesh files referenced (to copy
    with :func:`copy_meshes`)."""
    import coal as hppfcl  # noqa: PLC0415 - hpp-fcl, renamed coal (Pinocchio >= 3.4)
    import pinocchio as pin  # noqa: PLC0415

    meshes = []
    for g in visual_model.geometryObjects:
        bname, jMb = body_of(g)            # its body, and its joint frame in the body's frame
        place = jMb * g.placement
        geom = g.geometry
        if isinstance(geom, hppfcl.Cylinder):
            place = place * pin.SE3(_Y_TO_Z, np.zeros(3))
        fr = _offset_frame(carriers[bname], f"{g.name}_visual_frame", place, sub, f, xyz)
        ag = sub(fr, "attached_geometry")
        if g.meshPath:
            el = sub(ag, "Mesh", name=f"{g.name}_mesh")
            sub(el, "scale_factors", f(g.meshScale))
            sub(el, "mesh_file", Path(g.meshPath).name)
            meshes.append(g.meshPath)
        elif isinstance(geom, hppfcl.Box):
            el = sub(ag, "Brick", name=f"{g.name}_brick")
            sub(el, "half_lengths", f(np.asarray(geom.halfSide)))
        elif isinstance(geom, hppfcl.Cylinder):
            el = sub(ag, "Cylinder", name=f"{g.name}_cylinder")
            sub(el, "radius", f(geom.radius))
            sub(el, "half_height", f(geom.halfLength))
        elif isinstance(geom, hppfcl.Sphere):
            el = sub(ag, "Sphere", name=f"{g.name}_sphere")
            sub(el, "radius", f(geom.radius))
        else:                                      # nothing else is in fesmsk's models
            raise TypeError(f"visual {g.name}: {type(geom).__name__} is not exported")
        ap = sub(el, "Appearance")
        sub(ap, "color", f(np.asarray(g.meshColor)[:3]))
        sub(ap, "opacity", f(np.asarray(g.meshColor)[3]))
    return meshes


def copy_meshes(meshes, osim_path) -> list[Path]:
    """Copy the mesh files into ``Geometry/`` beside ``osim_path`` (once per file name)."""
    dest = Path(osim_path).parent / GEOMETRY_DIR
    out = []
    for src in dict.fromkeys(meshes):
        dest.mkdir(exist_ok=True)
        p = dest / Path(src).name
        if not p.exists():
            shutil.copyfile(src, p)
        out.append(p)
    return out
