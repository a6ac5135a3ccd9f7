"""The muscles table: a QAbstractTableModel over a core MuscleDatabase.

Rows are muscles; columns are the editable fields, the derived PCSA, F0 and
Lmax (read-only), then one "P/N" column per fiber type in rank order.  Every
edit is turned into a core command by the window's *commit* callable; the
model itself holds no rules.
"""
from __future__ import annotations

from PySide6.QtCore import QAbstractTableModel, QModelIndex, Qt
from PySide6.QtGui import QBrush, QColor, QFont

from vm_core.errors import VMError
from vm_core.fibertypes import FIELD_LABELS, GENERAL_FIELDS
from vm_core.limits import LMAX_PLAUSIBLE
from vm_core.muscles import MUSCLE_DESCRIPTIONS, MUSCLE_FIELDS, MUSCLE_LABELS, MUSCLE_UNITS
from vm_gui.common.fieldlabels import FieldLabels, general_label

#: (key, header, tooltip) of the derived, read-only columns
DERIVED = [
    ("pcsa", "PCSA\n(cm²)", "Physiological cross-sectional area, cm²: mass / (1.06 g/cm³ × L0). Read-only."),
    ("f0", "F0\n(N)", "Maximal isometric force, N: PCSA × specific tension of the fiber-type database. "
                      "Read-only."),
    ("lmax", "Lmax\n(L0)", "Maximal fascicle length at Lpath, in L0 (typically 1.0 to 1.4). Read-only."),
]

#: header of a fiber type's P/N column
FT_HEADER = "{ft}\n(PCSA/units)"

FIELD_KEYS = [a for a, _l, _u, _d in MUSCLE_FIELDS]
N_FIXED = len(FIELD_KEYS) + len(DERIVED)

INVALID = QColor(255, 200, 200)
DERIVED_BG = QColor(238, 238, 238)
UNNAMED_BG = QColor(255, 245, 200)


def _header(attr: str, label: str) -> str:
    u = MUSCLE_UNITS[attr]
    return f"{label}\n({u})" if u else label


def field_labels() -> FieldLabels:
    """The names the muscles window shows for the core's fields, from the
    tables its headers come from: the muscle columns (MUSCLE_FIELDS), the
    P/N column of each fiber type, and the general
    parameters as the parameters window shows them (:func:`general_label`).
    Refusals (of a cell, at export, in the preview) name fields by these."""
    labels = dict(MUSCLE_LABELS)
    labels["Muscle_Name"] = MUSCLE_LABELS["name"]
    labels["L0T/L0"] = f"{MUSCLE_LABELS['L0T']} / {MUSCLE_LABELS['L0']}"
    labels.update({a: general_label(a) for a, *_ in GENERAL_FIELDS})
    labels.update({"Recruitment_Rank": FIELD_LABELS["recruitment_rank"], "f05": FIELD_LABELS["f05"],
                   "fmin": FIELD_LABELS["fmin"], "fmax": FIELD_LABELS["fmax"]})
    column = FT_HEADER.replace("\n", " ")
    return FieldLabels(labels, {"PCSA/units of {ft}": column, "PCSA fraction of {ft}": "P in " + column,
                                "units of {ft}": "N in " + column})


class MuscleTableModel(QAbstractTableModel):
    """Table model over ``window.mdb``.

    Parameters
    ----------
    get_db : callable
        Returns the current :class:`~vm_core.muscles.MuscleDatabase`.
    commit : callable
        ``commit(row, column_key, text) -> str | None``: applies the edit as a
        core command; returns the refusal message or None.
    """

    def __init__(self, get_db, commit, parent=None):
        super().__init__(parent)
        self._get_db = get_db
        self._commit = commit
        #: (row, key) -> refusal message of the last invalid entry
        self.invalid: dict[tuple[int, str], str] = {}
        self._shape = (0, 0)
        self._keys: list[str] = []
        self._rekey()
        self._shape = (len(self.db.muscles), len(self._keys))

    # -- structure ---------------------------------------------------------------
    @property
    def db(self):
        return self._get_db()

    def _rekey(self):
        self._keys = FIELD_KEYS + [k for k, _h, _t in DERIVED] + ["ft:" + n for n in self.db.columns()]

    def column_key(self, column: int) -> str:
        return self._keys[column]

    def column_of(self, key: str) -> int:
        return self._keys.index(key)

    def fiber_type_column(self, ft: str) -> int:
        return self._keys.index("ft:" + ft)

    def fiber_type_of(self, column: int) -> str | None:
        k = self._keys[column]
        return k[3:] if k.startswith("ft:") else None

    def rowCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self.db.muscles)

    def columnCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self._keys)

    def refresh(self):
        """Re-read the database after a command, undo or file change."""
        keys_before = list(self._keys)
        self._rekey()
        shape = (len(self.db.muscles), len(self._keys))
        if shape != self._shape or keys_before != self._keys:
            self.beginResetModel()
            self._shape = shape
            self.invalid = {k: v for k, v in self.invalid.items() if k[0] < shape[0]}
            self.endResetModel()
        elif shape[0] and shape[1]:
            self.dataChanged.emit(self.index(0, 0), self.index(shape[0] - 1, shape[1] - 1))
            self.headerDataChanged.emit(Qt.Horizontal, 0, shape[1] - 1)

    def document_changed(self, changes):
        """Follow the window's document: rows added, removed or moved (or a new
        database) reset the table; changed muscles redraw their rows.  Undo and
        redo drop the refusal marks (what they refused is no longer asked)."""
        doc = self.parent().document
        if doc.cause in ("undo", "redo"):
            self.invalid.clear()
        if any(c.kind in ("added", "removed", "moved", "reset") for c in changes):
            self.reset_all()
            return
        if any(c.kind == "database" for c in changes) or any(c.collection == "fiber_types" for c in changes):
            self.refresh()
            return
        last = len(self._keys) - 1
        for c in changes:
            if c.kind == "changed" and c.collection == "muscles" and c.index is not None:
                self.dataChanged.emit(self.index(c.index, 0), self.index(c.index, last))

    def reset_all(self):
        self.beginResetModel()
        self.invalid.clear()
        self._rekey()
        self._shape = (len(self.db.muscles), len(self._keys))
        self.endResetModel()

    # -- data ----------------------------------------------------------------------
    def headerData(self, section, orientation, role=Qt.DisplayRole):
        if orientation == Qt.Vertical:
            if role == Qt.DisplayRole:
                return str(section + 1)
            return None
        if section >= len(self._keys):
            return None
        key = self._keys[section]
        if role == Qt.DisplayRole:
            if key in FIELD_KEYS:
                return _header(key, dict((a, l) for a, l, _u, _d in MUSCLE_FIELDS)[key])
            for k, h, _t in DERIVED:
                if k == key:
                    return h
            return FT_HEADER.format(ft=key[3:])
        if role == Qt.ToolTipRole:
            if key in FIELD_KEYS:
                u = MUSCLE_UNITS[key]
                return f"{MUSCLE_DESCRIPTIONS[key]}" + (f" [{u}]" if u else "")
            for k, _h, t in DERIVED:
                if k == key:
                    return t
            ft = key[3:]
            rank = self.db.fiber_type_db[ft].recruitment_rank
            return (f"Fiber type {ft} (recruitment rank {rank:g}): fraction of the muscle's PCSA and number "
                    "of motor units, typed as P/N, e.g. 0.5/2")
        return None

    def text(self, row: int, key: str) -> str:
        m = self.db.muscles[row]
        if key == "name":
            return m.name
        if key in FIELD_KEYS:
            return f"{getattr(m, key):g}"
        if key in ("pcsa", "f0", "lmax"):
            d = self.db.derived(row)
            return f"{getattr(d, key):.4g}"
        return m.allocation(key[3:]).text()

    def data(self, index, role=Qt.DisplayRole):
        if not index.isValid():
            return None
        row, key = index.row(), self._keys[index.column()]
        if row >= len(self.db.muscles):
            return None
        if role in (Qt.DisplayRole, Qt.EditRole):
            return self.text(row, key)
        if role == Qt.BackgroundRole:
            if (row, key) in self.invalid:
                return QBrush(INVALID)
            if key == "lmax" and not self.lmax_ok(row):
                return QBrush(INVALID)
            if key in ("pcsa", "f0", "lmax"):
                return QBrush(DERIVED_BG)
            if key == "name" and not self.db.muscles[row].name:
                return QBrush(UNNAMED_BG)
            if key == "name" and self.duplicate_name(row):
                return QBrush(INVALID)
            return None
        if role == Qt.ToolTipRole:
            if (row, key) in self.invalid:
                return "Refused: " + self.invalid[(row, key)]
            if key == "lmax" and not self.lmax_ok(row):
                lo, hi = LMAX_PLAUSIBLE
                return (f"Lmax {self.text(row, 'lmax')} L0 is outside the plausible {lo:g} to {hi:g} L0: check "
                        "L0, L0T and Lpath (saving asks; a model needs Lmax > 0)")
            if key == "name" and not self.db.muscles[row].name:
                return "A row without a name is not saved"
            if key == "name" and self.duplicate_name(row):
                return "Another muscle has this name: rename one (names must be unique to save)"
            if key.startswith("ft:"):
                a = self.db.muscles[row].allocation(key[3:])
                if a.n_units:
                    return f"method: {a.method_string}; units: " + ", ".join(f"{u:.4g}" for u in a.units)
            return None
        if role == Qt.TextAlignmentRole:
            return int(Qt.AlignVCenter | (Qt.AlignLeft if key == "name" else Qt.AlignRight))
        if role == Qt.FontRole and key in ("pcsa", "f0", "lmax"):
            f = QFont()
            f.setItalic(True)
            return f
        return None

    def same_value(self, row: int, key: str, text: str) -> bool:
        """True when *text* is what the cell holds already ('13.0' over 13,
        '0.50/2' over 0.5/2): such an entry is no edit and pushes nothing."""
        if text == self.text(row, key):
            return True
        m = self.db.muscles[row]
        try:
            if key.startswith("ft:"):
                from vm_core.muscles import parse_fraction_units
                P, N = parse_fraction_units(text, m.label, key[3:])
                a = m.allocation(key[3:])
                return P == a.fraction and N in (-1, a.n_units)
            if key in FIELD_KEYS and key != "name":
                return float(text) == float(getattr(m, key))
        except (ValueError, TypeError, ArithmeticError, VMError):
            return False
        return key == "name" and text.strip() == m.name

    def lmax_ok(self, row: int) -> bool:
        """The core's plausibility rule for the row's Lmax (SPEC 2.2)."""
        try:
            return self.db.lmax_plausible(row)
        except (VMError, ValueError, ArithmeticError):
            return False

    def duplicate_name(self, row: int) -> bool:
        name = self.db.muscles[row].name
        return bool(name) and sum(1 for x in self.db.muscles if x.name == name) > 1

    def flags(self, index):
        if not index.isValid():
            return Qt.NoItemFlags
        f = Qt.ItemIsEnabled | Qt.ItemIsSelectable
        if self._keys[index.column()] not in ("pcsa", "f0", "lmax"):
            f |= Qt.ItemIsEditable
        return f

    def setData(self, index, value, role=Qt.EditRole):
        if role != Qt.EditRole or not index.isValid():
            return False
        row, key = index.row(), self._keys[index.column()]
        if key in ("pcsa", "f0", "lmax"):
            return False
        if self.same_value(row, key, str(value)):
            self.invalid.pop((row, key), None)
            return False
        err = self._commit(row, key, str(value))
        if err:
            self.invalid[(row, key)] = err
            self.dataChanged.emit(index, index)
            return False
        self.invalid.pop((row, key), None)
        return True
