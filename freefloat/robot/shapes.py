"""What the replay draws of a whole robot (DESIGN §14): every URDF link at its true placement on
the FMUs' body it is lumped into (the base, or joint k's link), with the simple shapes of its
URDF, else the box of its inertia.

- A link's shapes are its ``<visual>`` primitives (box, cylinder, sphere) when it has no mesh
  visual, else its ``<collision>`` primitives when it has no mesh collision, else none: a link
  drawn by meshes only is drawn as the uniform box of its mass and inertia (``box``). Shapes
  below MIN_SIZE (placeholder spheres of 1 mm) are left out.
- The placements come from the tree stage (where it lumped each link), moved by the mount for
  the base's links; the drawing is written into the plant FMU as ``resources/drawing.json``
  (:func:`drawing_json`), beside ``parameters.txt``, which the binary does not read.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from freefloat.robot.geometry import Inertia, Placement

#: Shapes whose largest dimension is below this (m) are placeholders, not drawn.
MIN_SIZE = 0.005


@dataclass(frozen=True)
class Shape:
    """A URDF primitive in its link's frame: kind box (sides), cylinder (radius, length, along
    z) or sphere (radius); rgba where the URDF gives a colour."""

    kind: str
    size: tuple[float, ...]
    origin: Placement
    color: tuple[float, ...] | None = None


@dataclass(frozen=True)
class DrawnLink:
    """A URDF link as the replay draws it: on FMU body ``body`` (0 the base, k joint k's link),
    its link frame at ``placement`` in that body's frame, its shapes, else its inertia."""

    name: str
    body: int
    placement: Placement
    shapes: tuple[Shape, ...]
    inertia: Inertia  # in the link frame


def _floats(text: str | None, n: int) -> tuple[float, ...] | None:
    try:
        values = tuple(float(t) for t in (text or "").split())
    except ValueError:
        return None
    return values if len(values) == n and all(math.isfinite(v) for v in values) else None


def _origin(el) -> Placement:
    o = el.find("origin")
    xyz = _floats(o.get("xyz"), 3) if o is not None else None
    rpy = _floats(o.get("rpy"), 3) if o is not None else None
    return Placement.of_urdf_rpy(np.array(xyz or (0, 0, 0)), np.array(rpy or (0, 0, 0)))


def _primitive(el, colors: dict[str, tuple[float, ...]]) -> Shape | str | None:
    """The primitive of a <visual> or <collision>; "mesh" for a mesh; None if unreadable."""
    g = el.find("geometry")
    if g is None or len(g) == 0:
        return None
    kind = g[0].tag
    if kind == "mesh":
        return "mesh"
    if kind == "box":
        size = _floats(g[0].get("size"), 3)
    elif kind == "cylinder":
        r, length = _floats(g[0].get("radius"), 1), _floats(g[0].get("length"), 1)
        size = r + length if r and length else None
    elif kind == "sphere":
        size = _floats(g[0].get("radius"), 1)
    else:
        return None
    if size is None or max(size) < MIN_SIZE:
        return None
    m = el.find("material")
    color = None
    if m is not None:
        c = m.find("color")
        color = _floats(c.get("rgba"), 4) if c is not None else colors.get(m.get("name"))
    return Shape(kind, size, _origin(el), color)


def link_shapes(link, colors: dict[str, tuple[float, ...]]) -> tuple[Shape, ...]:
    """The simple shapes a <link> element is drawn with (this module's docstring)."""
    for tag in ("visual", "collision"):
        found = [_primitive(el, colors) for el in link.findall(tag)]
        if found and "mesh" not in found:
            return tuple(s for s in found if isinstance(s, Shape))
    return ()


def materials(root) -> dict[str, tuple[float, ...]]:
    """The robot's named <material> colours (rgba)."""
    out = {}
    for m in root.findall("material"):
        c = m.find("color")
        rgba = _floats(c.get("rgba"), 4) if c is not None else None
        if m.get("name") and rgba:
            out[m.get("name")] = rgba
    return out


def drawing_json(name: str, links: tuple[DrawnLink, ...]) -> bytes:
    """The drawing of a robot, as the plant FMU's resources/drawing.json (read by
    freefloat/view/robot.py): 4x4 placements row by row, shapes in the link frame, the link's
    mass, CoM and inertia tensor for those drawn as their inertia's box."""
    def matrix(p: Placement) -> list[float]:
        return [float(x) for x in p.matrix().reshape(-1)]

    out = []
    for d in links:
        out.append({"name": d.name, "body": d.body, "placement": matrix(d.placement),
                    "shapes": [{"kind": s.kind, "size": list(s.size), "origin": matrix(s.origin),
                                "color": list(s.color) if s.color else None}
                               for s in d.shapes],
                    "mass": float(d.inertia.mass), "com": [float(x) for x in d.inertia.com],
                    "tensor": [float(x) for x in d.inertia.tensor.reshape(-1)]})
    return json.dumps({"robot": name, "links": out}, indent=1).encode("utf-8")
