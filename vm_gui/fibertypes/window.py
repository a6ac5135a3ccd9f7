"""The fiber-type editor's main window (the original's main descriptor window).

A thin view over a core :class:`~vm_core.fibertypes.FiberTypeDatabase`: every
edit becomes a core command on :attr:`FiberTypesWindow.undo_stack`, every
question goes through :attr:`FiberTypesWindow.prompts`.
"""
from __future__ import annotations

import os

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QKeySequence
from PySide6.QtWidgets import (QAbstractItemView, QHBoxLayout, QLabel, QLineEdit, QPlainTextEdit,
                               QSplitter, QStyledItemDelegate, QTableView, QVBoxLayout, QWidget)

from vm_core import commands as C
from vm_core import shipped
from vm_core.errors import ValidationError
from vm_core.fibertypes import FiberTypeDatabase, plan_edit, plan_sarcomere_length
from vm_gui.common.docwindow import DocumentWindow
from vm_gui.common.prompts import PromptService

from . import helptexts
from .clipboard import Clipboard, ClipboardActions
from .curvespanel import CurvesPanel
from .fileactions import NEW_TEMPLATES, FileActions
from .models import SARCOMERE_LABEL, FiberTypeTableModel, field_labels, fmt

__all__ = ["FiberTypesWindow", "Clipboard", "NEW_TEMPLATES", "APP_TITLE"]

APP_TITLE = "Virtual Muscle Fiber Types"
RECENT_NAME = "vm-fibertypes"


class CommentsDelegate(QStyledItemDelegate):
    """Multi-line editor for the comments row; numbers use the default editor."""

    def __init__(self, model, parent=None):
        super().__init__(parent)
        self.model = model

    def createEditor(self, parent, option, index):
        if self.model.attr(index.row()) == "comments":
            e = QPlainTextEdit(parent)
            e.setTabChangesFocus(True)
            e.setObjectName("comments_editor")
            return e
        return super().createEditor(parent, option, index)

    def setEditorData(self, editor, index):
        if isinstance(editor, QPlainTextEdit):
            editor.setPlainText(index.data(Qt.EditRole) or "")
        else:
            super().setEditorData(editor, index)

    def setModelData(self, editor, model, index):
        if isinstance(editor, QPlainTextEdit):
            model.setData(index, editor.toPlainText(), Qt.EditRole)
        else:
            super().setModelData(editor, model, index)

    def updateEditorGeometry(self, editor, option, index):
        if isinstance(editor, QPlainTextEdit):
            r = option.rect
            r.setHeight(max(r.height(), 90))
            editor.setGeometry(r)
        else:
            super().updateEditorGeometry(editor, option, index)


class FiberTypesWindow(FileActions, ClipboardActions, DocumentWindow):
    """Main window of ``vm-fibertypes``.

    Parameters
    ----------
    db : FiberTypeDatabase, optional
        Database to show; default an untitled copy of the shipped feline one.
    prompts : PromptService, optional
        Answers every question (tests pass :class:`ScriptedPrompts`).
    """

    APP_NAME = RECENT_NAME
    TITLE = APP_TITLE
    UNTITLED = "Untitled"
    KIND = "fiber-type database"
    SAVE_SUGGESTION = "fiber_types.json"

    #: emitted after every change of the database (edit, undo, redo, open)
    databaseChanged = Signal()

    def __init__(self, db: FiberTypeDatabase | None = None, prompts: PromptService | None = None,
                 parent=None):
        super().__init__(db if db is not None else shipped.open_untitled(shipped.FELINE), prompts, parent)
        self.field_labels = field_labels()
        self.clipboard: Clipboard | None = None
        self.coefficients_window = None
        self.general_window = None
        self.help_windows = {}
        self._build_central()
        self.committing_line_edits.append(self.sarcomere_edit)
        self.build_menus()
        self.statusBar().showMessage("Ready")
        self.resize(1400, 900)
        self.update_title()
        self.show_database()

    # ------------------------------------------------------------------ layout
    def _build_central(self):
        self.sarcomere_edit = QLineEdit()
        self.sarcomere_edit.setObjectName("sarcomere_length")
        self.sarcomere_edit.setMaximumWidth(110)
        self.sarcomere_edit.setToolTip(helptexts.MAIN_HELP["sarcomere_length"])
        self.sarcomere_edit.editingFinished.connect(self._sarcomere_entered)
        self._sarcomere_busy = False
        self.clipboard_label = QLabel()
        self.clipboard_label.setObjectName("clipboard_label")
        self.file_label = QLabel()
        self.file_label.setObjectName("file_label")

        top = QHBoxLayout()
        sl = QLabel(f"{SARCOMERE_LABEL} (um):")
        sl.setToolTip(helptexts.MAIN_HELP["sarcomere_length"])
        top.addWidget(sl)
        top.addWidget(self.sarcomere_edit)
        top.addSpacing(24)
        top.addWidget(self.clipboard_label)
        top.addStretch(1)
        top.addWidget(self.file_label)

        self.model = FiberTypeTableModel(self)
        self.table = QTableView()
        self.table.setObjectName("fiber_table")
        self.table.setModel(self.model)
        self.table.setItemDelegate(CommentsDelegate(self.model, self.table))
        self.table.setSelectionBehavior(QAbstractItemView.SelectItems)
        self.table.setSelectionMode(QAbstractItemView.ExtendedSelection)
        self.table.setEditTriggers(QAbstractItemView.DoubleClicked | QAbstractItemView.EditKeyPressed
                                   | QAbstractItemView.AnyKeyPressed | QAbstractItemView.SelectedClicked)
        self.table.setHorizontalScrollMode(QAbstractItemView.ScrollPerPixel)
        self.table.horizontalHeader().setDefaultSectionSize(175)
        self.table.horizontalHeader().setMinimumSectionSize(80)
        self.table.verticalHeader().setDefaultSectionSize(28)
        self.table.setWordWrap(True)
        self.table.setRowHeight(self.model.row_of("comments"), 46)
        self.model.modelReset.connect(
            lambda: self.table.setRowHeight(self.model.row_of("comments"), 46))
        self.table.selectionModel().selectionChanged.connect(lambda *_: self.update_curves())
        self.table.horizontalHeader().sectionClicked.connect(lambda *_: self.update_curves())

        self.curves = CurvesPanel()
        self.curves.remember(RECENT_NAME)      # the drawn set and the plot settings of the last session
        self.curves.controlsChanged.connect(self.update_curves)
        self.curves.export_button.clicked.connect(self.committing(self.export_curves))

        left = QWidget()
        lv = QVBoxLayout(left)
        lv.setContentsMargins(0, 0, 0, 0)
        lv.addWidget(self.table)
        hint = QLabel("Fiber types are columns: double-click or type to edit, Enter commits, Escape "
                      "cancels, Tab moves on. 'Draw' above the plots chooses the fiber types drawn.")
        hint.setWordWrap(True)
        lv.addWidget(hint)

        self.splitter = QSplitter(Qt.Vertical)
        self.splitter.addWidget(left)
        self.splitter.addWidget(self.curves)
        self.splitter.setStretchFactor(0, 0)
        self.splitter.setStretchFactor(1, 1)
        self.splitter.setSizes([300, 570])

        central = QWidget()
        v = QVBoxLayout(central)
        v.addLayout(top)
        v.addWidget(self.splitter, 1)
        self.setCentralWidget(central)

    def _action(self, menu, text, slot, shortcut=None, tip="", name=None):
        return self.make_action(menu, text, slot, shortcut, tip, name)

    def build_menus(self):
        """The menu bar: one method per menu, so that other branches' entries merge."""
        self.build_fibertypes_file_menu()
        self.build_edit_menu()
        self.build_fibers_menu()
        self.build_help_menu()

    def build_fibertypes_file_menu(self):
        f = self.build_file_menu()
        self._action(f, "&Export Curves...", self.export_curves, "Ctrl+Shift+E",
                     "Save the curves as PNG, SVG or CSV")
        self.finish_file_menu(f)
        return f

    def build_edit_menu(self):
        e = self.menuBar().addMenu("&Edit")
        self.build_undo_actions(e)
        self.undo_action, self.redo_action = self.act_undo, self.act_redo
        e.addSeparator()
        self._action(e, "&Copy...", self.copy_fiber_type, QKeySequence.Copy,
                     "Copy a fiber type (with all its coefficients) to the clipboard")
        self._action(e, "Cu&t...", self.cut_fiber_type, QKeySequence.Cut,
                     "Move a fiber type to the clipboard, deleting it here")
        self._action(e, "&Paste...", self.paste_fiber_type, QKeySequence.Paste,
                     "Paste the clipboard's fiber type over a column or as a new column")
        self._action(e, "&Import...", self.import_fiber_type, "Ctrl+I",
                     "Copy a fiber type from another database file into the clipboard")
        e.addSeparator()
        self._action(e, "&Add Fiber Type", self.add_fiber_type, "Ctrl+Shift+N",
                     "Add a copy of the current fiber type under a new name")
        self._action(e, "&Delete Fiber Type", self.delete_fiber_type, "Ctrl+Delete",
                     "Delete the current fiber type")
        self._action(e, "Move Fiber Type &Left", lambda: self.move_fiber_type(-1), "Ctrl+Shift+Left",
                     "Move the current fiber type one column to the left")
        self._action(e, "Move Fiber Type &Right", lambda: self.move_fiber_type(+1), "Ctrl+Shift+Right",
                     "Move the current fiber type one column to the right")
        return e

    def build_fibers_menu(self):
        fb = self.menuBar().addMenu("F&ibers")
        self._action(fb, "Edit &Coefficients...", self.edit_coefficients, "Ctrl+E",
                     "Edit every coefficient of the current fiber type")
        self._action(fb, "&General Parameters...", self.edit_general_parameters, "Ctrl+G",
                     "Specific tension, viscosity, passive and tendon coefficients")
        return fb

    def build_help_menu(self):
        h = self.menuBar().addMenu("&Help")
        self._action(h, "&Help on This Window", self.help_on_this_window, QKeySequence.HelpContents,
                     "Definitions of the properties of the window you are in", name="action_help_on_this_window")
        self._action(h, "Help on &Coefficients", lambda: self.show_help("coefficients"), None,
                     "Definitions of the fiber coefficients", name="action_help_coefficients")
        self._action(h, "Help on &General Parameters", lambda: self.show_help("general"), None,
                     "Definitions of the general parameters", name="action_help_general")
        self._action(h, "Model &Equations", lambda: self.show_help("equations"), "Shift+F1",
                     "The model's equations", name="action_equations")
        self._action(h, "&About", self.about, None, "About this program", name="action_about")
        return h

    # ------------------------------------------------------------------ state
    def show_database(self) -> None:
        """Show the window's own labels again (the views follow the document)."""
        self.update_title()
        self.file_label.setText(self.db.path or "untitled (Save asks where)")
        if not self.sarcomere_edit.hasFocus() or not self._sarcomere_busy:
            self.sarcomere_edit.setText(fmt(self.db.general.sarcomere_length))
        self.clipboard_label.setText("Clipboard contains: " + (self.clipboard.source if self.clipboard
                                                                else "nothing"))
        self.update_curves()

    def refresh(self) -> None:
        """Show everything again (the clipboard changed)."""
        self.show_database()

    def _document_changed(self, changes) -> None:
        if any(c.kind == "reset" for c in changes):
            self.table.clearSelection()
        self.show_database()
        self.databaseChanged.emit()

    def selected_columns(self) -> list[int]:
        """Columns whose curves are drawn: the selected ones, else all."""
        cols = sorted({ix.column() for ix in self.table.selectionModel().selectedIndexes()})
        return cols or list(range(len(self.db.fiber_types)))

    def current_column(self) -> int | None:
        if not self.db.fiber_types:
            return None
        c = self.table.currentIndex().column()
        return c if 0 <= c < len(self.db.fiber_types) else 0

    def update_curves(self) -> None:
        self.curves.update_curves(self.db, self.selected_columns())

    def wait_for_idle(self) -> None:
        """Used by --screenshot: everything is drawn synchronously already."""
        self.update_curves()

    # ------------------------------------------------------------------ edits
    def edit_fiber_field(self, col: int, attr: str, value) -> str | None:
        """One edit of a fiber-type field, with the original's questions for
        V0.5 and f0.5 (the core's :func:`plan_edit` says what would be stored
        and whether to ask); returns None, or the refusal message."""
        ft = self.db.fiber_types[col]
        if attr not in ("v05", "f05"):
            return self.run(C.SetFiberField(self.db, col, attr, value))
        try:
            plan = plan_edit(ft, attr, value)
        except ValidationError as e:
            return self.refuse(self.refusal_text(e))
        if not plan.changed:
            return None
        if attr == "v05":
            scale_f05 = plan.ask and self.prompts.question(
                "Scale f0.5 too?",
                f"V0.5 of {ft.label} changes from {fmt(ft.v05)} to {fmt(plan.value)} L0/s; Vmax and bV "
                "are rescaled in proportion.\n\nAlso scale f0.5 (and the rise and fall times "
                "Tf1..Tf4) in proportion?", default=False)
            return self.run(C.SetV05(self.db, col, value, scale_f05=scale_f05))
        scale = "none"
        if plan.ask and self.prompts.question(
                "Rescale rise and fall times?",
                f"f0.5 of {ft.label} changes from {fmt(ft.f05)} to {fmt(plan.value)} pps.\n\nRescale the rise "
                "and fall times Tf1..Tf4 in proportion?", default=True):
            scale = "time-constants"
            if self.prompts.question(
                    "Scale V0.5 too?",
                    f"Also scale V0.5 of {ft.label} (and Vmax, bV) in proportion to f0.5?", default=False):
                scale = "time-constants-and-v05"
        return self.run(C.SetF05(self.db, col, value, scale=scale))

    def edit_general(self, attr: str, value) -> str | None:
        if attr == "comments":
            return self.run(C.SetDatabaseComment(self.db, value))
        if attr == "sarcomere_length":
            return self.edit_sarcomere_length(value)
        return self.run(C.SetGeneralParameter(self.db, attr, value))

    def edit_sarcomere_length(self, value) -> str | None:
        old = self.db.general.sarcomere_length
        try:
            plan = plan_sarcomere_length(self.db, value)
        except ValidationError as e:
            return self.refuse(self.refusal_text(e))
        if not plan.changed:
            return None
        rescale = plan.ask and self.prompts.question(
            "Rescale force-length?",
            f"The optimal sarcomere length changes from {fmt(old)} to {fmt(plan.value)} um.\n\nRescale the "
            "active force-length curves (FL_omega of every fiber type) and the passive PE2 curve, "
            "keeping the thick filament length constant?", default=True)
        return self.run(C.SetSarcomereLength(self.db, value, rescale=rescale))

    def _sarcomere_entered(self) -> None:
        if self._sarcomere_busy:
            return
        text = self.sarcomere_edit.text()
        try:
            if float(text) == self.db.general.sarcomere_length:
                return
        except ValueError:
            pass
        self._sarcomere_busy = True
        try:
            message = self.edit_sarcomere_length(text)
        finally:
            self._sarcomere_busy = False
        if message:
            self.sarcomere_edit.setStyleSheet("background: #ffbebe")
            self.sarcomere_edit.setToolTip("Refused: " + message)
        else:
            self.sarcomere_edit.setStyleSheet("")
            self.sarcomere_edit.setToolTip(helptexts.MAIN_HELP["sarcomere_length"])
        self.sarcomere_edit.setText(fmt(self.db.general.sarcomere_length))

    # ------------------------------------------------------------------ columns
    def add_fiber_type(self) -> None:
        self.run(C.AddFiberType(self.db, self.current_column()))
        self.table.setCurrentIndex(self.model.index(0, len(self.db.fiber_types) - 1))

    def delete_fiber_type(self) -> None:
        c = self.current_column()
        if c is None:
            self.statusBar().showMessage("The database has no fiber types", 6000)
            return
        self.run(C.RemoveFiberType(self.db, c))

    def move_fiber_type(self, step: int) -> None:
        c = self.current_column()
        if c is None or not 0 <= c + step < len(self.db.fiber_types):
            self.statusBar().showMessage("Cannot move the fiber type further", 6000)
            return
        row = max(0, self.table.currentIndex().row())
        if self.run(C.MoveFiberType(self.db, c, c + step)) is None:
            self.table.setCurrentIndex(self.model.index(row, c + step))

    # ------------------------------------------------------------------ windows
    def edit_coefficients(self, index: int | None = None) -> None:
        from .dialogs import CoefficientsWindow
        if not self.db.fiber_types:
            self.statusBar().showMessage("The database has no fiber types: add one first", 6000)
            return
        if self.coefficients_window is None:
            self.coefficients_window = CoefficientsWindow(self)
        i = self.current_column() if index is None else index
        self.coefficients_window.show_fiber(i)
        self.coefficients_window.show()
        self.coefficients_window.raise_()
        self.statusBar().showMessage(f"Editing the coefficients of {self.db.fiber_types[i].label}", 6000)

    def edit_general_parameters(self) -> None:
        from .dialogs import GeneralParametersWindow
        if self.general_window is None:
            self.general_window = GeneralParametersWindow(self)
        self.general_window.refresh()
        self.general_window.show()
        self.general_window.raise_()
        self.statusBar().showMessage("Editing the general parameters", 6000)

    def help_on_this_window(self) -> None:
        """F1: the help page of the window the user is in."""
        from PySide6.QtWidgets import QApplication
        active = QApplication.activeWindow()
        topic = ("coefficients" if active is not None and active is self.coefficients_window else
                 "general" if active is not None and active is self.general_window else "main")
        self.show_help(topic)

    def show_help(self, topic: str) -> None:
        from vm_gui.common.help_equations import equations_html
        from .dialogs import HelpWindow
        pages = {"main": ("Help: fiber types", helptexts.main_help_html),
                 "coefficients": ("Help: fiber coefficients", helptexts.coefficients_help_html),
                 "general": ("Help: general parameters", helptexts.general_help_html),
                 "equations": ("Model equations", equations_html)}
        title, html = pages[topic]
        w = self.help_windows.get(topic)
        if w is None:
            w = self.help_windows[topic] = HelpWindow(title, html(), self)
        w.show()
        w.raise_()
        self.statusBar().showMessage(title, 4000)

    def about(self) -> None:
        self.prompts.info("About", helptexts.ABOUT)
        self.statusBar().showMessage("Virtual Muscle for Python", 4000)
