"""The fiber-type database's general parameters, shown in the muscle app.

Version 4 keeps the specific tension and the tendon properties in the
fiber-type database; here they are shown read-only (a strip under the table
and a window listing all of them), with a button that opens the database in
vm-fibertypes.  When that file is saved the muscle app reloads it and the
derived F0 follows.
"""
from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QDialog, QFormLayout, QGroupBox, QHBoxLayout, QLabel, QPushButton, QVBoxLayout

from vm_core import shipped
from vm_core.fibertypes import GENERAL_DESCRIPTIONS, GENERAL_FIELDS, GENERAL_UNITS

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
        self.button = _open_button(window)
        lay.addWidget(self.button)

    def refresh(self):
        g = self.window.mdb.general
        for attr, lab in self.labels.items():
            lab.setText(f"{LABELS[attr]}: {_value(g, attr)}")


class FiberTypeParamsDialog(QDialog):
    """Every general parameter of the fiber-type database, read-only."""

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
        for attr, original, _u, _d, _default in GENERAL_FIELDS:
            lab = QLabel()
            lab.setToolTip(_tip(attr))
            name = QLabel(f"{original}:")
            name.setToolTip(_tip(attr))
            form.addRow(name, lab)
            self.values[attr] = lab
        lay.addLayout(form)
        self.note = QLabel("Version 4 keeps these in the fiber-type database, shared by every muscle that uses "
                           "it. Change them in vm-fibertypes; when the file is saved there, this database "
                           "reloads it and F0 follows.")
        self.note.setWordWrap(True)
        lay.addWidget(self.note)
        row = QHBoxLayout()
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
        extra = (" (a shipped database: vm-fibertypes opens an untitled copy; save it under a new name, then "
                 "File → Select Fiber Type Database here)") if shipped.is_shipped(ftdb.path) else ""
        self.source.setText(f"<b>{p}</b>{extra}")
        for attr, lab in self.values.items():
            lab.setText(_value(ftdb.general, attr))
