"""The fiber-type database's general parameters, shown in the muscle app.

Version 4 keeps the specific tension and the tendon properties in the
fiber-type database; here they are shown (a strip under the table and a
window listing all of them).  The specific tension and the tendon
coefficients, which the original edited from BuildMuscles' Muscles menu, can
be changed in that window: the fiber-type database file is written (a
shipped one as a copy where the user chooses) and the muscle database uses
it, so F0 follows.  The rest is changed in vm-fibertypes; when that file is
saved the muscle app reloads it.
"""
from __future__ import annotations

import os

from PySide6.QtCore import Qt
from PySide6.QtWidgets import (QDialog, QFormLayout, QGroupBox, QHBoxLayout, QLabel, QLineEdit, QPushButton,
                               QVBoxLayout)

import vm_core
from vm_core import commands as C
from vm_core import shipped
from vm_core.errors import ValidationError, VMError
from vm_core.fibertypes import (GENERAL_DESCRIPTIONS, GENERAL_FIELDS, GENERAL_UNITS, MUSCLE_EDITABLE_GENERAL,
                                with_general_parameters)
from vm_gui.common.fieldlabels import general_label
from vm_gui.common.prompts import SAVE_FILTER

SHOWN = ("specific_tension", "cT", "kT", "LrT", "sarcomere_length")
LABELS = {"specific_tension": "Specific tension", "cT": "cT", "kT": "kT", "LrT": "LrT",
          "sarcomere_length": "Sarcomere length"}


def _tip(attr: str) -> str:
    u = GENERAL_UNITS.get(attr, "")
    return GENERAL_DESCRIPTIONS.get(attr, attr) + (f" [{u}]" if u else "")


def _value(g, attr: str) -> str:
    u = GENERAL_UNITS.get(attr, "")
    return f"<b>{getattr(g, attr):.6g}</b> {u}".rstrip()


def _open_button(window) -> QPushButton:
    b = QPushButton("Open in vm-fibertypes…")
    b.setToolTip("Open the fiber-type database in vm-fibertypes to change the specific tension, tendon or "
                 "passive properties; saving it there updates F0 here")
    b.clicked.connect(lambda: window.open_fiber_types_app())
    return b


class FiberTypeParamsPanel(QGroupBox):
    """A strip under the muscles table with the parameters every muscle uses."""

    def __init__(self, window):
        super().__init__("Fiber-type database parameters (used by every muscle)")
        self.window = window
        lay = QHBoxLayout(self)
        self.labels = {}
        for attr in SHOWN:
            lab = QLabel()
            lab.setToolTip(_tip(attr))
            lay.addWidget(lab)
            self.labels[attr] = lab
        lay.addStretch(1)
        self.edit_button = QPushButton("Edit…")
        self.edit_button.setObjectName("edit_general_params")
        self.edit_button.setToolTip("Change the specific tension and the tendon coefficients (written to the "
                                    "fiber-type database; F0 follows)")
        self.edit_button.clicked.connect(window.committing(lambda: edit_general(window, "specific_tension")))
        lay.addWidget(self.edit_button)
        self.button = _open_button(window)
        lay.addWidget(self.button)

    def refresh(self):
        g = self.window.mdb.general
        for attr, lab in self.labels.items():
            lab.setText(f"{LABELS[attr]}: {_value(g, attr)}")


class FiberTypeParamsDialog(QDialog):
    """Every general parameter of the fiber-type database; the specific
    tension and the tendon coefficients can be changed here (the original's
    Muscles menu), which writes the fiber-type database."""

    def __init__(self, window):
        super().__init__(window)
        self.window = window
        self.setModal(False)
        self.setWindowTitle("Fiber-type database parameters — Virtual Muscle Muscles")
        lay = QVBoxLayout(self)
        self.source = QLabel()
        self.source.setWordWrap(True)
        lay.addWidget(self.source)
        form = QFormLayout()
        self.values = {}
        self.edits = {}
        for attr, _original, unit, _d, _default in GENERAL_FIELDS:
            name = QLabel(f"{general_label(attr)}:")
            name.setToolTip(_tip(attr))
            if attr in MUSCLE_EDITABLE_GENERAL:
                e = QLineEdit()
                e.setObjectName(f"edit_{attr}")
                e.setToolTip(_tip(attr))
                row = QHBoxLayout()
                row.addWidget(e)
                row.addWidget(QLabel(unit))
                form.addRow(name, row)
                self.edits[attr] = e
            else:
                lab = QLabel()
                lab.setToolTip(_tip(attr))
                form.addRow(name, lab)
                self.values[attr] = lab
        lay.addLayout(form)
        self.note = QLabel("Version 4 keeps these in the fiber-type database, shared by every muscle that uses "
                           "it. The specific tension (F0 = PCSA x specific tension) and the tendon "
                           "coefficients can be changed here: Write saves them into the fiber-type database "
                           "file (a shipped database is saved as a copy where you choose) and F0 follows. "
                           "The other parameters are changed in vm-fibertypes.")
        self.note.setWordWrap(True)
        lay.addWidget(self.note)
        row = QHBoxLayout()
        self.write_button = QPushButton("Write to Fiber-Type Database…")
        self.write_button.setObjectName("write_general")
        self.write_button.setToolTip("Save the changed specific tension and tendon coefficients into the "
                                     "fiber-type database file; F0 of every muscle follows")
        self.write_button.clicked.connect(self.write)
        row.addWidget(self.write_button)
        self.button = _open_button(window)
        row.addWidget(self.button)
        row.addStretch(1)
        close = QPushButton("Close")
        close.clicked.connect(self.close)
        row.addWidget(close)
        lay.addLayout(row)
        self.setAttribute(Qt.WA_DeleteOnClose, True)
        window.share_actions(self)
        window.document.subscribe(self._document_changed)
        self.refresh()

    def _document_changed(self, _changes):
        self.refresh()

    def closeEvent(self, event):
        self.window.document.unsubscribe(self._document_changed)
        self.window.forget_window(self)
        super().closeEvent(event)

    def refresh(self):
        ftdb = self.window.mdb.fiber_type_db
        p = ftdb.path or self.window.mdb.fiber_type_path or "(none)"
        extra = (" (a shipped database: Write saves a copy where you choose, and this muscle database then "
                 "uses it)") if shipped.is_shipped(ftdb.path) or not ftdb.path else ""
        self.source.setText(f"<b>{p}</b>{extra}")
        for attr, lab in self.values.items():
            lab.setText(_value(ftdb.general, attr))
        for attr, e in self.edits.items():
            e.setText(f"{getattr(ftdb.general, attr):.10g}")
            e.setStyleSheet("")

    def focus(self, attr: str) -> None:
        e = self.edits[attr]
        e.setFocus()
        e.selectAll()

    def write(self) -> bool:
        """Write the edited values into the fiber-type database (see :func:`write_general`)."""
        ok = write_general(self.window, {a: e.text() for a, e in self.edits.items()})
        if ok:
            self.refresh()
        return ok


def _naming(dest, e) -> str:
    """The error *e* about file *dest*, naming it once."""
    text = str(e)
    return text if str(dest) in text else f"{dest}: {text}"


def write_general(window, values: dict) -> bool:
    """Set general parameters *values* (attr -> text) of the muscle
    database's fiber-type database, save that file (asking where when it is
    a shipped or unsaved one) and use the saved file, so that F0 follows.
    The change of database is one undoable step; False when refused,
    cancelled or unwritable (reported)."""
    mdb = window.mdb
    old = mdb.fiber_type_db
    try:
        new = with_general_parameters(old, values)
    except (ValidationError, KeyError) as e:
        window.prompts.error("Value refused", window.refusal_text(e))
        return False
    if new is None:
        window.statusBar().showMessage("No parameter changed", 5000)
        return False
    dest = old.path
    if not dest or shipped.is_shipped(dest) or not os.path.isfile(dest):
        base = os.path.basename(dest) if dest else "fiber_types.json"
        folder = os.path.dirname(os.path.abspath(mdb.path)) if mdb.path else os.getcwd()
        dest = window.prompts.save_file(
            "Save the fiber-type database as" + (" (the shipped one is never overwritten)" if dest else ""),
            SAVE_FILTER, os.path.join(folder, base))
        if not dest:
            return False
        if shipped.is_shipped(dest):
            window.prompts.error("Cannot save there", f"{dest} is a shipped database: choose another name")
            return False
    watched = window._watcher.files()
    if watched:
        window._watcher.removePaths(watched)     # our own write is not an outside change to reload
    try:
        new.save(dest)
    except (VMError, OSError, ValueError) as e:
        window.prompts.error("Cannot save the fiber-type database", _naming(dest, e))
        window._watch_fiber_type_file()
        return False
    changed = ", ".join(f"{general_label(a)} {getattr(new.general, a):g}" for a in MUSCLE_EDITABLE_GENERAL
                        if getattr(new.general, a) != getattr(old.general, a))
    try:
        written = vm_core.load(dest)
    except (VMError, OSError) as e:
        window.prompts.error("Cannot read the fiber-type database back", _naming(dest, e))
        window._watch_fiber_type_file()
        return False
    cmd = C.ChangeFiberTypeDatabase(mdb, written, {}, str(dest))
    cmd.label = f"Write {changed} to {os.path.basename(dest)}"
    ok = window.run(cmd) is None
    window._watch_fiber_type_file()
    if ok:
        window.statusBar().showMessage(f"{changed} written to {dest}; F0 follows", 10000)
    return ok


def add_menu_entries(window, menu) -> None:
    """The original's "Change specific tension" and "Edit tendon properties"
    in the muscle app's Muscles menu (made by the window's make_action: the
    cell being typed is committed first)."""
    for text, attr, tip in (("Change &Specific Tension…", "specific_tension",
                             "Specific tension of the fiber-type database (F0 = PCSA x specific tension)"),
                            ("Edit &Tendon Properties…", "cT",
                             "Tendon coefficients cT, kT, LrT of the fiber-type database")):
        window.make_action(menu, text, lambda attr=attr: edit_general(window, attr), None, tip,
                           name=f"action_general_{attr}")


def edit_general(window, attr: str) -> FiberTypeParamsDialog:
    """Show the parameters window (the open one, if any) with *attr*'s field
    ready to type."""
    open_ = [d for d in window.secondary_windows if isinstance(d, FiberTypeParamsDialog) and d.isVisible()]
    d = open_[0] if open_ else window.show_fiber_type_params()
    d.raise_()
    d.activateWindow()
    d.focus(attr)
    return d
