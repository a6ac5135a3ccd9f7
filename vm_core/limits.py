"""Size limits and the geometry plausibility rule (SPEC 2.2 and 8).

Every limit is checked before anything of that size is allocated: at entry,
when a file is loaded and when a model is built.

>>> check_unit_count("muscle 'Soleus'", "S", 3)
3
>>> lmax_plausible(1.3), lmax_plausible(2.5)
(True, False)
"""
from __future__ import annotations

import math
import operator

from .errors import ValidationError

#: Motor units per fiber type of one muscle (the manual advises 3-5 model
#: units per type; a model's cost grows with N).
MAX_UNITS_PER_TYPE = 1000
#: Fiber types in one fiber-type database.
MAX_FIBER_TYPES = 100
#: Muscles in one muscle database.
MAX_MUSCLES = 10000
#: Size of any file read (database, model file, input CSV), bytes.
MAX_FILE_BYTES = 100 * 1000 * 1000
#: The derived Lmax (in L0) is plausible in this closed interval (SPEC 2.2).
LMAX_PLAUSIBLE = (0.5, 1.8)


def unit_count_rule() -> str:
    return (f"at most {MAX_UNITS_PER_TYPE} units per fiber type (the manual advises 3-5 model units "
            "per type; a model's cost grows with the number of units)")


def whole_number(owner: str, field: str, value) -> int:
    """*value* as a non-negative int, or :class:`ValidationError`.

    Accepts ints and integral floats ("2.0"); refuses 2.7, -3, NaN, inf,
    True and strings that are not numbers.  Never overflows.
    """
    if isinstance(value, bool):
        raise ValidationError(owner, field, value, "must be a non-negative whole number")
    if isinstance(value, str):
        from .fibertypes import parse_number
        value = parse_number(owner, field, value)
    try:
        n = operator.index(value)
    except TypeError:
        try:
            x = float(value)
        except (TypeError, ValueError, OverflowError):
            raise ValidationError(owner, field, value, "must be a non-negative whole number") from None
        if not math.isfinite(x) or x != int(x):
            raise ValidationError(owner, field, value, "must be a non-negative whole number")
        n = int(x)
    if n < 0:
        raise ValidationError(owner, field, value, "must be a non-negative whole number")
    return n


def check_unit_count(owner: str, fiber_type: str, value) -> int:
    """The number of units of *fiber_type*: a whole number 0..MAX_UNITS_PER_TYPE.

    Raises
    ------
    ValidationError
        Naming the owner, the fiber type, the value and the limit.
    """
    field = f"units of {fiber_type}" if fiber_type else "units"
    n = whole_number(owner, field, value)
    if n > MAX_UNITS_PER_TYPE:
        raise ValidationError(owner, field, value, unit_count_rule())
    return n


def check_room(owner: str, what: str, n_now: int, adding: int, limit: int) -> None:
    """Refuse adding *adding* items of *what* to *n_now* beyond *limit*
    (fiber types per database, muscles per database), before anything is added."""
    if n_now + adding > limit:
        raise ValidationError(owner, f"number of {what}", n_now + adding, f"at most {limit} {what} per database")


def lmax_plausible(lmax) -> bool:
    """True when a derived Lmax (L0) lies in [0.5, 1.8] (SPEC 2.2)."""
    try:
        x = float(lmax)
    except (TypeError, ValueError):
        return False
    return math.isfinite(x) and LMAX_PLAUSIBLE[0] <= x <= LMAX_PLAUSIBLE[1]


def lmax_buildable(lmax) -> bool:
    """True when a model can be built with this Lmax: finite and > 0."""
    try:
        x = float(lmax)
    except (TypeError, ValueError):
        return False
    return math.isfinite(x) and x > 0
