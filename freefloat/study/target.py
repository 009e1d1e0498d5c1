"""The physically consistent target generator of a study's [target] table (DESIGN §10).

    [target]
    shape = ["box", "cylinder", "ellipsoid"]   # one shape, or a list to choose from
    size = [0.3, 1.2]          # m: each extent (box edges; cylinder diameter and length;
                               # ellipsoid diameters), drawn independently
    density = [50.0, 400.0]    # kg/m³ -> mass = density · volume; or instead:
    # mass = { dist = "loguniform", low = 10.0, high = 500.0 }   # kg
    com = [[-0.1, 0.1], [-0.1, 0.1], [0.3, 0.8]]   # m, CoM in the end-effector frame
    attitude = "random"        # uniform on SO(3) (default) or "aligned" (body axes = EE axes)
    component = "plant"        # whose target.* parameters are written

Each range is [low, high] (uniform), a number (fixed) or a distribution table as in
[sample.*]. The inertia about the CoM is that of the solid body in its own axes (positive
and satisfying the triangle inequality by construction), rotated by the sampled attitude:
I = R diag(I_1, I_2, I_3) Rᵀ, so products of inertia occur. It is written as
target.inertia[1..6] = (I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) in end-effector axes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from scipy.spatial.transform import Rotation

SHAPES = ("box", "cylinder", "ellipsoid")
KEYS = {"shape", "size", "density", "mass", "com", "attitude", "component"}


def volume(shape: str, d: np.ndarray) -> float:
    """Volume of the body with extents d (m): box edges, cylinder (diameter, -, length) and
    ellipsoid diameters."""
    if shape == "box":
        return float(d[0] * d[1] * d[2])
    if shape == "cylinder":
        return float(math.pi * (d[0] / 2) ** 2 * d[2])
    return float(math.pi / 6 * d[0] * d[1] * d[2])


def principal_inertia(shape: str, mass: float, d: np.ndarray) -> np.ndarray:
    """Principal moments (kg m²) about the CoM of a homogeneous solid with extents d (m)."""
    if shape == "box":
        a2, b2, c2 = d * d
        return mass / 12 * np.array([b2 + c2, a2 + c2, a2 + b2])
    if shape == "cylinder":  # axis z, radius d[0]/2 (d[1] is tied to d[0]), length d[2]
        r2, l2 = (d[0] / 2) ** 2, d[2] ** 2
        return mass * np.array([(3 * r2 + l2) / 12, (3 * r2 + l2) / 12, r2 / 2])
    a2, b2, c2 = (d / 2) ** 2  # semi-axes
    return mass / 5 * np.array([b2 + c2, a2 + c2, a2 + b2])


def check_inertia(six: list[float], rtol: float = 1e-12) -> str | None:
    """What is wrong with an inertia tensor (I_xx, I_yy, I_zz, I_xy, I_yz, I_xz) about the
    CoM, or None: positive definite, and each principal moment at most the sum of the other
    two (a rigid body's masses lie in space). rtol: of the largest moment, for round-off."""
    xx, yy, zz, xy, yz, xz = six
    ic = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    if not np.all(np.isfinite(ic)):
        return "is not finite"
    ev = np.linalg.eigvalsh(ic)
    tol = rtol * max(abs(ev).max(), 1e-300)
    if ev[0] <= tol:
        return f"is not positive definite (principal moments {ev[0]:.4g}, {ev[1]:.4g}, " \
               f"{ev[2]:.4g} kg m²)"
    if ev[2] > ev[0] + ev[1] + tol:
        return f"violates the triangle inequality ({ev[2]:.4g} > {ev[0]:.4g} + {ev[1]:.4g})"
    return None


@dataclass(frozen=True)
class TargetSpec:
    component: str
    shapes: tuple[str, ...]
    size: Any                     # Dist
    density: Any | None           # Dist, or None when the mass is drawn
    mass: Any | None
    com: tuple[Any, Any, Any]
    attitude: str

    def keys(self) -> list[str]:
        p = f"{self.component}.target"
        return ([f"{p}.mass"] + [f"{p}.com[{k}]" for k in (1, 2, 3)]
                + [f"{p}.inertia[{k}]" for k in range(1, 7)])

    def draw(self, rng: np.random.Generator) -> dict[str, float]:
        """One body: shape, extents, mass, CoM, attitude; always drawn in this order."""
        shape = self.shapes[int(rng.integers(len(self.shapes)))]
        d = np.array([self.size.draw(rng) for _ in range(3)])
        if shape == "cylinder":
            d[1] = d[0]
        mass = (self.density.draw(rng) * volume(shape, d) if self.density is not None
                else self.mass.draw(rng))
        com = [c.draw(rng) for c in self.com]
        r = (Rotation.random(rng=rng).as_matrix() if self.attitude == "random"
             else np.eye(3))
        ic = r @ np.diag(principal_inertia(shape, mass, d)) @ r.T
        six = [ic[0, 0], ic[1, 1], ic[2, 2], ic[0, 1], ic[1, 2], ic[0, 2]]
        return dict(zip(self.keys(), [mass, *com, *map(float, six)]))


def parse_target(where: str, t: Any, parse_dist: Callable[[str, Any], Any],
                 error: type[Exception]) -> TargetSpec:
    """Checks a [target] table: known keys and shapes, positive sizes and densities or
    masses (a body of zero extent or mass has no positive definite inertia)."""
    if not isinstance(t, dict):
        raise error(f"{where}: must be a table")
    unknown = set(t) - KEYS
    if unknown:
        raise error(f"{where}: unknown key '{sorted(unknown)[0]}' (known: "
                    f"{', '.join(sorted(KEYS))})")
    shapes = t.get("shape", "box")
    shapes = tuple(shapes) if isinstance(shapes, list) else (shapes,)
    for s in shapes:
        if s not in SHAPES:
            raise error(f"{where}: unknown shape {s!r} (known: {', '.join(SHAPES)})")
    if "size" not in t:
        raise error(f"{where}: missing 'size' (m)")
    if ("density" in t) == ("mass" in t):
        raise error(f"{where}: give either 'density' (kg/m³) or 'mass' (kg)")
    size = _positive(f"{where} size", t["size"], parse_dist, error)
    density = _positive(f"{where} density", t["density"], parse_dist, error) \
        if "density" in t else None
    mass = _positive(f"{where} mass", t["mass"], parse_dist, error) if "mass" in t else None
    com = t.get("com", [0.0, 0.0, 0.0])
    if not isinstance(com, list) or len(com) != 3:
        raise error(f"{where}: 'com' must list three ranges (x, y, z in m)")
    com = tuple(parse_dist(f"{where} com[{k + 1}]", c) for k, c in enumerate(com))
    attitude = t.get("attitude", "random")
    if attitude not in ("random", "aligned"):
        raise error(f"{where}: attitude {attitude!r} is neither 'random' nor 'aligned'")
    component = t.get("component", "plant")
    if not isinstance(component, str) or not component:
        raise error(f"{where}: 'component' must be a component name")
    return TargetSpec(component, shapes, size, density, mass, com, attitude)


def _positive(where: str, spec: Any, parse_dist, error):
    """A range whose every draw is positive: a normal distribution can go below zero."""
    d = parse_dist(where, spec)
    if d.kind == "normal":
        raise error(f"{where}: a normal distribution can draw values <= 0; use uniform, "
                    "loguniform or choice")
    values = d.args[0] if d.kind == "choice" else d.args[:1]
    bad = [v for v in values if isinstance(v, (bool, str)) or not v > 0]
    if bad:
        raise error(f"{where}: non-physical range (values must be > 0, got {bad[0]!r})")
    return d
