"""The fiber-type database's general parameters, shown in the muscle app.

Version 4 keeps the specific tension and the tendon properties in the
fiber-type database; here they are shown read-only, with a button that opens
the database in vm-fibertypes.  When that file is saved the muscle app
reloads it and the derived F0 follows.
"""
from __future__ import annotations

from PySide6.QtWidgets import QGroupBox, QHBoxLayout, QLabel, QPushButton

from vm_core.fibertypes import GENERAL_DESCRIPTIONS, GENERAL_UNITS

SHOWN = ("specific_tension", "cT", "kT", "LrT", "sarcomere_length")
LABELS = {"specific_tension": "Specific tension", "cT": "cT", "kT": "kT", "LrT": "LrT",
          "sarcomere_length": "Sarcomere length"}


class FiberTypeParamsPanel(QGroupBox):
    def __init__(self, window):
        super().__init__("Fiber-type database parameters (used by every muscle)")
        self.window = window
        lay = QHBoxLayout(self)
        self.labels = {}
        for attr in SHOWN:
            lab = QLabel()
            lab.setToolTip(f"{GENERAL_DESCRIPTIONS.get(attr, attr)} [{GENERAL_UNITS.get(attr, '')}]".replace(
                " []", ""))
            lay.addWidget(lab)
            self.labels[attr] = lab
        lay.addStretch(1)
        self.button = QPushButton("Fiber-type database parameters…")
        self.button.setToolTip("Open the fiber-type database in vm-fibertypes to change the specific tension, "
                               "tendon or passive properties; saving it there updates F0 here")
        self.button.clicked.connect(lambda: window.open_fiber_types_app())
        lay.addWidget(self.button)

    def refresh(self):
        g = self.window.mdb.general
        for attr, lab in self.labels.items():
            u = GENERAL_UNITS.get(attr, "")
            lab.setText(f"{LABELS[attr]}: <b>{getattr(g, attr):.6g}</b> {u}".rstrip())
