"""Units of SSP connectors and FMU variables, and the conversion between two of them.

A unit is its SI base-unit exponents plus factor and offset (SSP 1.0 ssc:BaseUnit, FMI 2.0
BaseUnit): value_SI = factor * value + offset. Two units are compatible when their exponents
agree. A unit known only by name (no definition) is compatible only with the same name.
"""

from __future__ import annotations

from dataclasses import dataclass

BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


@dataclass(frozen=True)
class Unit:
    name: str
    exponents: tuple[int, ...] | None  # None: no definition available, compare by name
    factor: float = 1.0
    offset: float = 0.0

    def __str__(self) -> str:
        return self.name


DIMENSIONLESS = Unit("1", (0,) * len(BASE))


def from_base(name: str, base: object | None) -> Unit:
    """Builds a Unit from an object with the BaseUnit attributes (fmpy's SSP Unit or FMI
    BaseUnit); base None means the unit has no definition."""
    if base is None:
        return Unit(name, None)
    return Unit(name, tuple(int(getattr(base, b, 0) or 0) for b in BASE),
                float(getattr(base, "factor", 1.0) or 1.0),
                float(getattr(base, "offset", 0.0) or 0.0))


def is_dimensionless(unit: Unit) -> bool:
    return unit.exponents == DIMENSIONLESS.exponents and unit.factor == 1.0 and unit.offset == 0.0


def compatible(a: Unit, b: Unit) -> bool:
    if a.name == b.name:
        return True
    return a.exponents is not None and a.exponents == b.exponents


def equivalent(a: Unit, b: Unit) -> bool:
    """Same quantity on the same scale (e.g. 'N.m' and 'J' with identical definitions)."""
    if a.name == b.name:
        return True
    return compatible(a, b) and a.factor == b.factor and a.offset == b.offset


def conversion(src: Unit, dst: Unit) -> tuple[float, float]:
    """(factor, offset) such that value_dst = factor * value_src + offset.

    The caller checks compatible(src, dst) first."""
    if src.name == dst.name or src.exponents is None:
        return 1.0, 0.0
    return src.factor / dst.factor, (src.offset - dst.offset) / dst.factor
