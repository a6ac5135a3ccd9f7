"""The windows' names of the core's fields, for refusal messages.

The core names a refused field by its attribute (``sarcomere_length``,
``L0T``), its original name (``Fiber_Type_Name``) or a phrase of its own
(``units of S``); a window shows its own label (a row or column header, a
form label).  A :class:`FieldLabels` maps the one to the other and rewrites a
core refusal (a :class:`~vm_core.errors.ValidationError`, or an error raised
from one, such as the model builder's) so that it names the field as the
window shows it.  Each window builds its table from the same lists its
headers come from, so the two cannot drift.  The core keeps its own names.
"""
from __future__ import annotations

import re

from vm_core.errors import ValidationError
from vm_core.fibertypes import GENERAL_LABELS


def general_label(attr: str) -> str:
    """The label of general parameter *attr* in every window of both apps
    (the core's GENERAL_LABELS): 'Specific tension', 'PE1 rest length (Lr1)'."""
    return "Comments" if attr == "comments" else GENERAL_LABELS.get(attr, attr)


def _pattern(template: str) -> re.Pattern:
    """'unit {k} of {ft}' -> a regex with groups k and ft."""
    parts = re.split(r"(\{k\}|\{ft\})", template)
    rx = "".join("(?P<k>[0-9]+)" if p == "{k}" else "(?P<ft>.+)" if p == "{ft}" else re.escape(p)
                 for p in parts)
    return re.compile(rx + r"\Z")


class FieldLabels:
    """Core field name -> the label a window shows.

    Parameters
    ----------
    labels : dict
        Exact core field names (attributes, original names, the core's
        labels) -> the window's label.
    patterns : dict
        Core phrases naming a fiber type or a unit, written with ``{ft}``
        and ``{k}`` ('units of {ft}') -> the window's label in the same
        placeholders ('Units (N) of {ft}').
    fallback : FieldLabels, optional
        Asked for a field this table does not know (a secondary window falls
        back to its main window's names).
    """

    def __init__(self, labels=None, patterns=None, fallback: "FieldLabels | None" = None):
        self.labels = dict(labels or {})
        self.patterns = [(_pattern(k), v) for k, v in (patterns or {}).items()]
        self.fallback = fallback

    def label(self, field: str) -> str | None:
        """The window's label of core *field*, or None when it has none."""
        if field in self.labels:
            return self.labels[field]
        for rx, out in self.patterns:
            m = rx.match(field)
            if m:
                d = m.groupdict()
                return out.format(ft=d.get("ft", ""), k=d.get("k", ""))
        return self.fallback.label(field) if self.fallback is not None else None

    def message(self, e: BaseException) -> str:
        """The text of refusal *e* with its field named as the window shows it."""
        text = str(e).strip("'\"") if isinstance(e, KeyError) else str(e)
        v = _validation_error(e)
        if v is None:
            return text
        shown = self.label(v.field)
        if not shown or shown == v.field:
            return text
        return text.replace(str(v), str(ValidationError(v.owner, shown, v.value, v.rule)), 1)


def _validation_error(e: BaseException) -> ValidationError | None:
    """*e*, or the ValidationError it was raised from (the model builder
    re-raises the core's refusal as a ModelError with the same text)."""
    seen = set()
    while e is not None and id(e) not in seen:
        if isinstance(e, ValidationError):
            return e
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return None
