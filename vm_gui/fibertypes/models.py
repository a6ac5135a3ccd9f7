"""Qt table models over a core :class:`~vm_core.fibertypes.FiberTypeDatabase`.

The models only show the core's values and hand edits to a *controller*
(the main window), which turns them into core commands on the undo stack.
A refused value keeps the old one and marks the cell (red background and
the core's message as tooltip) until that cell is next edited successfully.
"""
from __future__ import annotations

from PySide6.QtCore import QAbstractTableModel, QModelIndex, Qt
from PySide6.QtGui import QBrush, QColor

from vm_core.fibertypes import (COEFFICIENT_GROUPS, FIELD_LABELS, FIELD_UNITS, GENERAL_DEFAULTS,
                                GENERAL_DESCRIPTIONS, GENERAL_FIELDS, GENERAL_UNITS)
from vm_gui.common.fieldlabels import FieldLabels, general_label

from .helptexts import COEFFICIENT_HELP, GENERAL_HELP, MAIN_FIELDS, MAIN_HELP

REFUSED_BRUSH = QBrush(QColor(255, 190, 190))
DERIVED_BRUSH = QBrush(QColor(235, 240, 250))


#: the main window's label of the sarcomere-length field
SARCOMERE_LABEL = general_label("sarcomere_length")


def field_labels() -> FieldLabels:
    """The names vm-fibertypes shows for the core's fields, from the tables
    its headers come from: the main grid's rows and the coefficients'
    (FIELD_LABELS), the general parameters' rows (:func:`general_label`) and
    the sarcomere-length field.  Refusals name fields by these."""
    labels = dict(FIELD_LABELS)
    labels.update({"Fiber_Type_Name": FIELD_LABELS["name"], "Recruitment_Rank": FIELD_LABELS["recruitment_rank"]})
    labels.update({a: general_label(a) for a, *_ in GENERAL_FIELDS})
    labels["sarcomere length"] = SARCOMERE_LABEL
    return FieldLabels(labels)


def fmt(value) -> str:
    """Display form of a number: up to 6 significant digits."""
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def edit_text(value) -> str:
    """Edit form of a number: exact, so re-committing it changes nothing."""
    if isinstance(value, float):
        short = f"{value:.12g}"
        return short if float(short) == value else repr(value)
    return str(value)


def _unit(u: str) -> str:
    return f" ({u})" if u else ""


def same_value(old, text) -> bool:
    """True when *text* is what the cell already holds (no edit to make)."""
    if isinstance(old, str):
        return old == text
    try:
        return float(str(text).strip()) == old
    except (TypeError, ValueError):
        return False


class _MarkingModel(QAbstractTableModel):
    """Shared behaviour: refusal marks, a controller, a guard against re-entrant
    commits (a prompt opened while an editor commits makes it commit again)."""

    def __init__(self, controller, parent=None):
        super().__init__(parent)
        self.controller = controller
        self.refused: dict[tuple[int, int], str] = {}
        self._busy = False
        controller.document.subscribe(self.document_changed)

    def document_changed(self, changes) -> None:
        """The document changed: undo / redo drop refusal marks (the value
        they refused is no longer the question), then show it again."""
        if self.controller.document.cause in ("undo", "redo", "replace") and self.refused:
            self.refused.clear()
        if any(c.kind in ("added", "removed", "moved", "reset") for c in changes):
            self.beginResetModel()
            self.refused.clear()
            self._shape = (self.rowCount(), self.columnCount())
            self.endResetModel()
        else:
            self.changed(changes)

    def changed(self, changes) -> None:
        """Fields changed (no object added, removed or moved)."""
        self.refresh()

    def mark(self, row: int, col: int, message: str) -> None:
        self.refused[(row, col)] = message
        ix = self.index(row, col)
        self.dataChanged.emit(ix, ix)

    def unmark(self, row: int, col: int) -> None:
        if self.refused.pop((row, col), None) is not None:
            ix = self.index(row, col)
            self.dataChanged.emit(ix, ix)

    def clear_marks(self) -> None:
        if self.refused:
            self.refused.clear()
            self.refresh()

    def refresh(self) -> None:
        """The database changed: show it again (reset when the shape changed)."""
        if (self.rowCount(), self.columnCount()) != getattr(self, "_shape", None):
            self.beginResetModel()
            self.refused.clear()
            self.endResetModel()
        elif self.rowCount() and self.columnCount():
            self.dataChanged.emit(self.index(0, 0), self.index(self.rowCount() - 1, self.columnCount() - 1))
            self.headerDataChanged.emit(Qt.Horizontal, 0, self.columnCount() - 1)
        self._shape = (self.rowCount(), self.columnCount())

    def _commit(self, row: int, col: int, fn) -> bool:
        if self._busy:
            return False
        self._busy = True
        try:
            message = fn()
        finally:
            self._busy = False
        if message:
            self.mark(row, col, message)
            return False
        self.unmark(row, col)
        return True

    def _mark_roles(self, row, col, role):
        msg = self.refused.get((row, col))
        if msg is None:
            return None
        if role == Qt.BackgroundRole:
            return REFUSED_BRUSH
        if role == Qt.ToolTipRole:
            return "Refused: " + msg
        return None


class FiberTypeTableModel(_MarkingModel):
    """The main window's grid: one column per fiber type, one row per
    visible property (name, rank, V0.5, f0.5, Fmin, Fmax, comments)."""

    FIELDS = MAIN_FIELDS

    def __init__(self, controller, parent=None):
        super().__init__(controller, parent)
        self._shape = (self.rowCount(), self.columnCount())

    @property
    def db(self):
        return self.controller.db


    def rowCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self.FIELDS)

    def columnCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self.db.fiber_types)

    def attr(self, row: int) -> str:
        return self.FIELDS[row]

    def row_of(self, attr: str) -> int:
        return self.FIELDS.index(attr)

    def duplicate(self, col: int) -> bool:
        """Column *col*'s name is used by another column (marked while typing, not only at save)."""
        name = self.db.fiber_types[col].name
        return bool(name) and sum(1 for ft in self.db.fiber_types if ft.name == name) > 1

    def changed(self, changes) -> None:
        if any("name" in c.fields for c in changes):      # duplicates may have appeared or gone
            return self.refresh()
        last = self.rowCount() - 1
        for c in changes:
            if c.kind == "changed" and c.collection == "fiber_types" and c.index is not None:
                self.dataChanged.emit(self.index(0, c.index), self.index(last, c.index))
                self.headerDataChanged.emit(Qt.Horizontal, c.index, c.index)

    def data(self, index, role=Qt.DisplayRole):
        if not index.isValid():
            return None
        r, c = index.row(), index.column()
        a = self.FIELDS[r]
        ft = self.db.fiber_types[c]
        value = getattr(ft, a)
        marked = self._mark_roles(r, c, role)
        if marked is not None:
            return marked
        if a == "name" and role in (Qt.BackgroundRole, Qt.ToolTipRole) and self.duplicate(c):
            return REFUSED_BRUSH if role == Qt.BackgroundRole else (
                f"Another fiber type is called {value!r}: rename one (names must be unique to save)")
        if role == Qt.DisplayRole:
            if a == "comments":
                return value.replace("\n", " \u23ce ")
            return fmt(value)
        if role == Qt.EditRole:
            return value if a in ("name", "comments") else edit_text(value)
        if role == Qt.ToolTipRole:
            return f"{FIELD_LABELS[a]}{_unit(FIELD_UNITS.get(a, ''))} of {ft.label}: {fmt(value)}\n{MAIN_HELP[a]}"
        if role == Qt.TextAlignmentRole and a not in ("name", "comments"):
            return int(Qt.AlignRight | Qt.AlignVCenter)
        return None

    def headerData(self, section, orientation, role=Qt.DisplayRole):
        if orientation == Qt.Vertical:
            if not 0 <= section < len(self.FIELDS):
                return None
            a = self.FIELDS[section]
            if role == Qt.DisplayRole:
                return FIELD_LABELS[a] + _unit(FIELD_UNITS.get(a, ""))
            if role == Qt.ToolTipRole:
                return MAIN_HELP[a]
            return None
        if not 0 <= section < len(self.db.fiber_types):
            return None
        if role == Qt.DisplayRole:
            name = self.db.fiber_types[section].name
            return f"{section + 1}: {name}" if name else f"{section + 1}: (unnamed, not saved)"
        if role == Qt.ToolTipRole:
            from .dialogs import model_check_text
            return f"Column {section + 1}. " + model_check_text(self.db.fiber_types[section])
        return None

    def flags(self, index):
        if not index.isValid():
            return Qt.NoItemFlags
        return Qt.ItemIsEnabled | Qt.ItemIsSelectable | Qt.ItemIsEditable

    def setData(self, index, value, role=Qt.EditRole):
        if role != Qt.EditRole or not index.isValid():
            return False
        r, c = index.row(), index.column()
        a = self.FIELDS[r]
        if same_value(getattr(self.db.fiber_types[c], a), value):
            self.unmark(r, c)
            return True
        return self._commit(r, c, lambda: self.controller.edit_fiber_field(c, a, value))


class _ParameterTableModel(_MarkingModel):
    """A table of named parameters, one per row, with one editable VALUE column."""

    HEADERS: list = []
    VALUE = 1

    def columnCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self.HEADERS)

    def headerData(self, section, orientation, role=Qt.DisplayRole):
        if role == Qt.DisplayRole and orientation == Qt.Horizontal and 0 <= section < len(self.HEADERS):
            return self.HEADERS[section]
        return None

    def flags(self, index):
        if not index.isValid():
            return Qt.NoItemFlags
        f = Qt.ItemIsEnabled | Qt.ItemIsSelectable
        return f | Qt.ItemIsEditable if index.column() == self.VALUE else f


class CoefficientModel(_ParameterTableModel):
    """The coefficients of one fiber type, grouped by curve: one row per
    coefficient, columns Curve / Coefficient / Value / Unit."""

    HEADERS = ["Curve", "Coefficient", "Value", "Unit"]
    VALUE = 2

    def __init__(self, controller, parent=None):
        super().__init__(controller, parent)
        self.rows = [(g, a) for g, attrs in COEFFICIENT_GROUPS for a in attrs]
        fts = self.db.fiber_types
        #: the fiber type shown: followed by identity when columns move or go
        self.fiber_obj = fts[0] if fts else None
        self._last_index = 0
        self._shape = (self.rowCount(), self.columnCount())

    @property
    def db(self):
        return self.controller.db

    @property
    def fiber_index(self) -> int:
        self.fiber()
        return self._last_index

    def fiber(self):
        fts = self.db.fiber_types
        if not fts:
            self.fiber_obj = None
            return None
        i = self.controller.document.index_of(self.fiber_obj) if self.fiber_obj is not None else None
        if i is None:   # deleted (or a new database): its neighbour
            i = max(0, min(self._last_index, len(fts) - 1))
            self.fiber_obj = fts[i]
        self._last_index = i
        return self.fiber_obj

    def set_fiber(self, i: int) -> None:
        fts = self.db.fiber_types
        self.fiber_obj = fts[i] if 0 <= i < len(fts) else None
        self._last_index = max(0, i)
        self.refused.clear()
        self.refresh()

    def document_changed(self, changes) -> None:
        if any(c.kind == "reset" for c in changes):
            self.fiber_obj, self._last_index = None, 0
        super().document_changed(changes)

    def rowCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self.rows)

    def row_of(self, attr: str) -> int:
        return [a for _g, a in self.rows].index(attr)

    def group_starts(self):
        """(first row, row count) of every curve group, for spans."""
        out, start = [], 0
        for _g, attrs in COEFFICIENT_GROUPS:
            out.append((start, len(attrs)))
            start += len(attrs)
        return out

    def data(self, index, role=Qt.DisplayRole):
        ft = self.fiber()
        if not index.isValid() or ft is None:
            return None
        r, c = index.row(), index.column()
        g, a = self.rows[r]
        value = getattr(ft, a)
        if c == self.VALUE:
            marked = self._mark_roles(r, c, role)
            if marked is not None:
                return marked
        if role == Qt.DisplayRole:
            return [g, a, fmt(value), FIELD_UNITS.get(a, "") or "-"][c]
        if role == Qt.EditRole and c == self.VALUE:
            return edit_text(value)
        if role == Qt.ToolTipRole:
            return f"{a}{_unit(FIELD_UNITS.get(a, ''))} of {ft.label}: {fmt(value)}\n{COEFFICIENT_HELP[a]}"
        if role == Qt.TextAlignmentRole and c == self.VALUE:
            return int(Qt.AlignRight | Qt.AlignVCenter)
        if role == Qt.BackgroundRole and c != self.VALUE:
            return DERIVED_BRUSH
        return None

    def setData(self, index, value, role=Qt.EditRole):
        ft = self.fiber()
        if role != Qt.EditRole or not index.isValid() or index.column() != self.VALUE or ft is None:
            return False
        r = index.row()
        a = self.rows[r][1]
        if same_value(getattr(ft, a), value):
            self.unmark(r, self.VALUE)
            return True
        i = self.fiber_index
        return self._commit(r, self.VALUE, lambda: self.controller.edit_fiber_field(i, a, value))


class GeneralModel(_ParameterTableModel):
    """The database's general parameters (without the sarcomere length, which
    the main window shows) and its comment: Parameter / Value / Unit / Default."""

    HEADERS = ["Parameter", "Value", "Unit", "Default"]
    VALUE = 1

    def __init__(self, controller, parent=None):
        super().__init__(controller, parent)
        self.attrs = [a for a, *_ in GENERAL_FIELDS if a != "sarcomere_length"] + ["comments"]
        self._shape = (self.rowCount(), self.columnCount())

    @property
    def db(self):
        return self.controller.db

    def rowCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self.attrs)

    def row_of(self, attr: str) -> int:
        return self.attrs.index(attr)

    def attr(self, row: int) -> str:
        return self.attrs[row]

    def data(self, index, role=Qt.DisplayRole):
        if not index.isValid():
            return None
        r, c = index.row(), index.column()
        a = self.attrs[r]
        value = getattr(self.db.general, a)
        if c == self.VALUE:
            marked = self._mark_roles(r, c, role)
            if marked is not None:
                return marked
        if role == Qt.DisplayRole:
            if a == "comments":
                return ["Comments", value.replace("\n", " \u23ce "), "", ""][c]
            return [general_label(a), fmt(value), GENERAL_UNITS.get(a, "") or "-", fmt(GENERAL_DEFAULTS[a])][c]
        if role == Qt.EditRole and c == self.VALUE:
            return value if a == "comments" else edit_text(value)
        if role == Qt.ToolTipRole:
            desc = GENERAL_DESCRIPTIONS.get(a, "comments")
            return f"{desc}{_unit(GENERAL_UNITS.get(a, ''))}: {fmt(value)}\n{GENERAL_HELP[a]}"
        if role == Qt.TextAlignmentRole and c == self.VALUE and a != "comments":
            return int(Qt.AlignRight | Qt.AlignVCenter)
        if role == Qt.BackgroundRole and c != self.VALUE:
            return DERIVED_BRUSH
        return None

    def setData(self, index, value, role=Qt.EditRole):
        if role != Qt.EditRole or not index.isValid() or index.column() != self.VALUE:
            return False
        r = index.row()
        a = self.attrs[r]
        if same_value(getattr(self.db.general, a), value):
            self.unmark(r, self.VALUE)
            return True
        return self._commit(r, self.VALUE, lambda: self.controller.edit_general(a, value))
