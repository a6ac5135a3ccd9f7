"""Apportioning a fiber type's PCSA among its motor units (SPEC 2.2).

Each function returns the unit PCSAs as fractions of the whole muscle's
PCSA, in recruitment order within the fiber type.
"""
from __future__ import annotations

import math

from .errors import ValidationError
from .limits import MAX_UNITS_PER_TYPE, unit_count_rule

METHODS = ("default", "geometric", "equal", "manual")


def apportion_default(fraction: float, n_units: int, rank: float, fiber_type: str = "") -> list[float]:
    """The rank rule: unit k gets P (R + k) / sum_i (R + i).

    Parameters
    ----------
    fraction : float
        P, the fiber type's fraction of muscle PCSA.
    n_units : int
        N, number of units.
    rank : float
        R, the fiber type's recruitment rank; R + 1 must be > 0.
    """
    if n_units <= 0:
        return []
    if not rank + 1 > 0:
        raise ValidationError(f"fiber type {fiber_type!r}", "Recruitment_Rank", rank,
                              "default apportioning needs rank + 1 > 0; use equal or geometric")
    w = [rank + k for k in range(1, n_units + 1)]
    s = sum(w)
    return [fraction * x / s for x in w]


def apportion_geometric(fraction: float, n_units: int, g: float, fiber_type: str = "") -> list[float]:
    """Each unit (1 + g) times the one before, normalised to *fraction*; g > -1."""
    if n_units <= 0:
        return []
    if not g > -1:
        raise ValidationError(f"fiber type {fiber_type!r}", "fractional increase", g, "must be > -1")
    try:
        w = [(1.0 + g) ** k for k in range(n_units)]
        s = math.fsum(w)
        out = [fraction * x / s for x in w]
    except (OverflowError, ZeroDivisionError):
        out = [math.inf]
    if not all(math.isfinite(x) for x in out):
        raise ValidationError(f"fiber type {fiber_type!r}", "fractional increase", g,
                              f"too large for {n_units} units (the largest unit would overflow)")
    return out


def apportion_equal(fraction: float, n_units: int) -> list[float]:
    """P / N each."""
    if n_units <= 0:
        return []
    return [fraction / n_units] * n_units


def apportion(method: str, fraction: float, n_units: int, rank: float = 0.0, g: float = 0.0,
              fiber_type: str = "") -> list[float]:
    """Dispatch on *method* ("default", "geometric", "equal")."""
    if n_units > MAX_UNITS_PER_TYPE:
        raise ValidationError(f"fiber type {fiber_type!r}", "units", n_units, unit_count_rule())
    if method == "default":
        return apportion_default(fraction, n_units, rank, fiber_type)
    if method == "geometric":
        return apportion_geometric(fraction, n_units, g, fiber_type)
    if method == "equal":
        return apportion_equal(fraction, n_units)
    raise ValueError(f"cannot apportion by method {method!r}")


def format_method(method: str, g: float = 0.0) -> str:
    """Stored string of a method, e.g. '0.2-geometric'."""
    if method == "geometric":
        return f"{float(g)!r}-geometric"
    return method


def parse_method(s: str) -> tuple[str, float]:
    """Parse a stored method string into (method, g)."""
    s = (s or "default").strip()
    if s.endswith("-geometric"):
        text = s[: -len("-geometric")].strip()
        if "_" in text:
            raise ValueError(f"unknown apportion method {s!r}")
        g = float(text)
        if not math.isfinite(g):
            raise ValueError(f"apportion method {s!r}: the fractional increase must be finite")
        return "geometric", g
    if s in ("default", "equal", "manual"):
        return s, 0.0
    raise ValueError(f"unknown apportion method {s!r}")
