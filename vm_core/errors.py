"""Error types of the core.

Every refusal of a value is a :class:`ValidationError` whose message names
the object (fiber type or muscle), the field, the value and the rule.  Every
file that cannot be read is a :class:`FileFormatError` naming the file and
what is wrong with it.
"""
from __future__ import annotations


class VMError(Exception):
    """Base class of every error raised on purpose by :mod:`vm_core`."""


class ValidationError(VMError, ValueError):
    """A value breaks a rule.

    Parameters
    ----------
    owner : str
        What holds the value, e.g. ``"fiber type 'S'"`` or ``"muscle 'Soleus'"``.
    field : str
        Field name as the user knows it (``"f0.5"``, ``"Mass"``, ``"FL_omega"``).
    value : object
        The refused value.
    rule : str
        The rule it breaks, e.g. ``"must be > 0"``.
    """

    def __init__(self, owner: str, field: str, value, rule: str):
        self.owner = owner
        self.field = field
        self.value = value
        self.rule = rule
        super().__init__(f"{owner}: {field} = {short_repr(value)} refused: {rule}")


def short_repr(value, limit: int = 60) -> str:
    """repr(value), cut to *limit* characters (a 400-digit integer stays one short line)."""
    try:
        r = repr(value)
    except ValueError:   # an int beyond Python's digit limit
        r = f"<integer of {value.bit_length()} bits>"
    return r if len(r) <= limit else r[: limit - 3] + "..."


class FileFormatError(VMError):
    """A file is truncated, corrupt, foreign or of the wrong kind."""

    def __init__(self, path, reason: str):
        self.path = str(path)
        self.reason = reason
        super().__init__(f"{self.path}: {reason}")


class FiberTypeFileNotFound(VMError, FileNotFoundError):
    """The fiber-type database of a muscle database could not be found."""

    def __init__(self, muscle_file, looked_for: list[str]):
        self.muscle_file = str(muscle_file)
        self.looked_for = list(looked_for)
        super().__init__(
            f"{self.muscle_file}: fiber-type database not found; looked for "
            + ", ".join(self.looked_for)
            + " (use --fiber-types to name it)"
        )


class MappingError(VMError):
    """A new fiber-type database cannot cover the fiber types in use."""
