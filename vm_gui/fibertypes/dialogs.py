"""Secondary windows: fiber coefficients, general parameters, help pages.

They are non-modal and edit through the main window (the controller), so
their edits share its undo stack and refresh every view.
"""
from __future__ import annotations

from PySide6.QtCore import Qt
from PySide6.QtWidgets import (QAbstractItemView, QComboBox, QDialog, QHBoxLayout, QHeaderView,
                               QLabel, QPushButton, QTableView, QTextBrowser, QVBoxLayout)

from vm_core.errors import ValidationError

from .models import CoefficientModel, GeneralModel


def model_check_text(ft) -> str:
    """The core's model-building verdict on *ft*, for display."""
    if ft is None:
        return ""
    try:
        ft.check_for_model()
    except ValidationError as e:
        return f"A model cannot be built from it yet: {e}"
    return "These coefficients can build a model."


def _table(model, name: str) -> QTableView:
    t = QTableView()
    t.setObjectName(name)
    t.setModel(model)
    t.setSelectionMode(QAbstractItemView.SingleSelection)
    t.setEditTriggers(QAbstractItemView.DoubleClicked | QAbstractItemView.EditKeyPressed
                      | QAbstractItemView.AnyKeyPressed | QAbstractItemView.SelectedClicked)
    t.verticalHeader().setVisible(False)
    t.horizontalHeader().setStretchLastSection(True)
    t.verticalHeader().setDefaultSectionSize(24)
    return t


class SecondaryWindow(QDialog):
    """A non-modal window of the main window: it shares every shortcut of the
    main window's menus (Ctrl+Z, Ctrl+S, ...) and follows its document.
    Escape outside an editor does not close it (an editor's Escape cancels
    the edit, as everywhere)."""

    def __init__(self, main):
        super().__init__(main)
        self.main = main
        self.setModal(False)
        main.share_actions(self)
        main.document.subscribe(self._document_changed)

    def _document_changed(self, _changes) -> None:
        self.show_labels()

    def show_labels(self) -> None:
        """Titles and other labels (the tables follow the document themselves)."""

    def keyPressEvent(self, event) -> None:
        if event.key() == Qt.Key_Escape:
            event.accept()
            return
        super().keyPressEvent(event)


class CoefficientsWindow(SecondaryWindow):
    """The original's fiber specifics window: every coefficient of one fiber
    type, grouped by curve, with previous / next fiber and back to main."""

    def __init__(self, main):
        super().__init__(main)
        self.setObjectName("coefficients_window")
        self.model = CoefficientModel(main, self)
        self.fiber_combo = QComboBox()
        self.fiber_combo.setObjectName("coefficients_fiber")
        self.fiber_combo.setToolTip("Fiber type whose coefficients are shown")
        self.fiber_combo.currentIndexChanged.connect(self._combo_changed)
        self.prev_button = QPushButton("< Edit Prev Fiber")
        self.prev_button.setObjectName("prev_fiber")
        self.next_button = QPushButton("Edit Next Fiber >")
        self.next_button.setObjectName("next_fiber")
        self.back_button = QPushButton("Back to Main Window")
        self.back_button.setObjectName("back_to_main")
        self.help_button = QPushButton("Help")
        self.help_button.setObjectName("coefficients_help")
        # a coefficient being typed is committed to the fiber type it was typed for, then the next is shown
        self.prev_button.clicked.connect(main.committing(lambda: self.show_fiber(self.model.fiber_index - 1)))
        self.next_button.clicked.connect(main.committing(lambda: self.show_fiber(self.model.fiber_index + 1)))
        self.back_button.clicked.connect(self.back_to_main)
        self.help_button.clicked.connect(lambda: main.show_help("coefficients"))

        self.model_check = QLabel()
        self.model_check.setObjectName("model_check")
        self.model_check.setWordWrap(True)
        self.table = _table(self.model, "coefficients_table")
        self.table.setColumnWidth(0, 150)
        self.table.setColumnWidth(1, 110)
        self.table.setColumnWidth(2, 120)
        self._set_spans()

        top = QHBoxLayout()
        top.addWidget(QLabel("Fiber type:"))
        top.addWidget(self.fiber_combo, 1)
        top.addWidget(self.prev_button)
        top.addWidget(self.next_button)
        bottom = QHBoxLayout()
        bottom.addWidget(QLabel("Time constants in ms. Edits can be undone from the main window (Ctrl+Z)."))
        bottom.addStretch(1)
        bottom.addWidget(self.help_button)
        bottom.addWidget(self.back_button)
        lay = QVBoxLayout(self)
        lay.addLayout(top)
        lay.addWidget(self.table, 1)
        lay.addWidget(self.model_check)
        lay.addLayout(bottom)
        self.resize(560, 840)
        self.refresh()

    def _set_spans(self):
        self.table.clearSpans()
        for start, n in self.model.group_starts():
            if n > 1:
                self.table.setSpan(start, 0, n, 1)

    def show_fiber(self, i: int) -> None:
        n = len(self.main.db.fiber_types)
        if n == 0:
            return
        self.model.set_fiber(max(0, min(i, n - 1)))
        self.refresh()

    def _combo_changed(self, i: int) -> None:
        if i >= 0 and i != self.model.fiber_index:
            self.model.set_fiber(i)
            self.refresh()

    def refresh(self) -> None:
        self.model.refresh()
        self.show_labels()

    def show_labels(self) -> None:
        fts = self.main.db.fiber_types
        ft = self.model.fiber()
        self.fiber_combo.blockSignals(True)
        self.fiber_combo.clear()
        self.fiber_combo.addItems([f"{i + 1}: {f.name or '(unnamed)'}" for i, f in enumerate(fts)])
        self.fiber_combo.setCurrentIndex(self.model.fiber_index if fts else -1)
        self.fiber_combo.blockSignals(False)
        self.prev_button.setEnabled(self.model.fiber_index > 0)
        self.next_button.setEnabled(self.model.fiber_index < len(fts) - 1)
        self.model_check.setText(model_check_text(ft))
        name = ft.name if ft is not None and ft.name else "(no fiber type)"
        self.setWindowTitle(f"Coefficients of {name} \u2014 {self.main.display_name()}")

    def back_to_main(self) -> None:
        self.hide()
        self.main.raise_()
        self.main.activateWindow()


class GeneralParametersWindow(SecondaryWindow):
    """Specific tension, viscosity, PE1, PE2 and tendon coefficients of the
    database, with units and the original's defaults."""

    def __init__(self, main):
        super().__init__(main)
        self.setObjectName("general_window")
        self.model = GeneralModel(main, self)
        self.table = _table(self.model, "general_table")
        from .window import CommentsDelegate
        self.table.setItemDelegate(CommentsDelegate(self.model, self.table))   # comments: several lines
        self.table.horizontalHeader().setSectionResizeMode(0, QHeaderView.ResizeToContents)
        self.help_button = QPushButton("Help")
        self.help_button.setObjectName("general_help")
        self.help_button.clicked.connect(lambda: main.show_help("general"))
        self.back_button = QPushButton("Back to Main Window")
        self.back_button.setObjectName("general_back")
        self.back_button.clicked.connect(self.hide)
        note = QLabel("Shared by every fiber type of the database. The optimal sarcomere length is "
                      "set in the main window.")
        note.setWordWrap(True)
        bottom = QHBoxLayout()
        bottom.addStretch(1)
        bottom.addWidget(self.help_button)
        bottom.addWidget(self.back_button)
        lay = QVBoxLayout(self)
        lay.addWidget(note)
        lay.addWidget(self.table, 1)
        lay.addLayout(bottom)
        self.resize(560, 480)
        self.refresh()

    def refresh(self) -> None:
        self.model.refresh()
        self.show_labels()

    def show_labels(self) -> None:
        self.setWindowTitle(f"General parameters \u2014 {self.main.display_name()}")


class HelpWindow(QDialog):
    """A page of help (HTML), non-modal."""

    def __init__(self, title: str, html: str, parent=None):
        super().__init__(parent)
        self.setWindowTitle(title)
        self.setModal(False)
        self.browser = QTextBrowser()
        self.browser.setObjectName("help_browser")
        self.browser.setOpenExternalLinks(True)
        self.browser.setHtml(html)
        close = QPushButton("Close")
        close.clicked.connect(self.close)
        lay = QVBoxLayout(self)
        lay.addWidget(self.browser, 1)
        row = QHBoxLayout()
        row.addStretch(1)
        row.addWidget(close)
        lay.addLayout(row)
        self.resize(720, 640)
        self.setAttribute(Qt.WA_DeleteOnClose, False)
