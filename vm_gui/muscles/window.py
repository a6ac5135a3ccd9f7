"""The main window of vm-muscles (the original's BuildMuscles descriptor window).

A thin view over :mod:`vm_core`: the table shows a
:class:`~vm_core.muscles.MuscleDatabase`; every edit is a core command pushed
on a QUndoStack; every question goes through ``self.prompts``.
"""
from __future__ import annotations

import os
import subprocess

from PySide6.QtCore import QFileSystemWatcher, Qt
from PySide6.QtGui import QActionGroup, QKeySequence
from PySide6.QtWidgets import QAbstractItemView, QHBoxLayout, QLabel, QSplitter, QTableView, QVBoxLayout, QWidget

import vm_core
from vm_core import commands as C
from vm_core import shipped
from vm_core.errors import VMError
from vm_core.muscles import OUTPUTS, RECRUITMENT, MuscleDatabase, parse_fraction_units
from vm_gui.common.docwindow import DocumentWindow
from vm_gui.common.prompts import PromptService

from . import exporting, helptexts
from .editactions import EditActions
from .fileactions import FileActions
from .table import MuscleTableModel, field_labels

APP_NAME = "vm-muscles"
TITLE_SUFFIX = "Virtual Muscle Muscles"



class MusclesWindow(FileActions, EditActions, DocumentWindow):
    """Main window over one muscle database.

    Parameters
    ----------
    mdb : MuscleDatabase, optional
        Without it, an untitled copy of the shipped sample muscle database.
    prompts : PromptService, optional
        Answers every question (tests pass :class:`ScriptedPrompts`).
    launcher : callable, optional
        ``launcher(argv)`` starts a program (default :func:`subprocess.Popen`).
    """

    APP_NAME = APP_NAME
    TITLE = TITLE_SUFFIX
    UNTITLED = "untitled.json"
    KIND = "muscle database"
    SAVE_SUGGESTION = "muscles.json"

    def __init__(self, mdb: MuscleDatabase | None = None, prompts: PromptService | None = None,
                 launcher=None):
        super().__init__(mdb if mdb is not None else shipped.open_untitled(shipped.SAMPLE_MUSCLES), prompts)
        self.launcher = launcher if launcher is not None else (lambda argv: subprocess.Popen(argv))
        self.field_labels = field_labels()
        self.clipboard: list = []
        self.clipboard_source = ""
        self.help_windows: dict = {}
        self._watcher = QFileSystemWatcher(self)
        self._watcher.fileChanged.connect(self._fiber_type_file_changed)

        self.model = MuscleTableModel(lambda: self.mdb, self._commit_cell, self)
        self.document.subscribe(self.model.document_changed)
        self._build_ui()
        self.build_menus()
        self.show_database(new=True)
        self.statusBar().showMessage("Ready")

    @property
    def mdb(self) -> MuscleDatabase:
        return self.document.db

    # ------------------------------------------------------------------ UI
    def _build_ui(self):
        central = QWidget(self)
        lay = QVBoxLayout(central)
        top = QHBoxLayout()
        self.ft_label = QLabel()
        self.ft_label.setToolTip("The fiber-type database this muscle database uses (File → Select Fiber "
                                 "Type Database to change it)")
        self.clip_label = QLabel()
        self.clip_label.setToolTip("Muscles in the clipboard (Edit → Copy / Cut, Muscles → Import muscle)")
        top.addWidget(self.ft_label, 3)
        top.addWidget(self.clip_label, 2)
        lay.addLayout(top)

        self.table = QTableView()
        self.table.setModel(self.model)
        self.table.setSelectionBehavior(QAbstractItemView.SelectItems)
        self.table.setSelectionMode(QAbstractItemView.ExtendedSelection)
        self.table.setEditTriggers(QAbstractItemView.DoubleClicked | QAbstractItemView.EditKeyPressed
                                   | QAbstractItemView.AnyKeyPressed | QAbstractItemView.SelectedClicked)
        self.table.setAlternatingRowColors(True)
        self.table.horizontalHeader().setDefaultSectionSize(78)
        self.table.verticalHeader().setDefaultSectionSize(24)
        self.table.setWordWrap(False)
        self.table.horizontalHeader().setMinimumSectionSize(60)
        self.model.modelReset.connect(self._size_columns)
        self._size_columns()
        self.model.modelReset.connect(self._selection_hooks)

        from .params import FiberTypeParamsPanel
        from .preview import PreviewPanel
        self.params = FiberTypeParamsPanel(self)
        self.preview = PreviewPanel(self)

        left = QWidget()
        ll = QVBoxLayout(left)
        ll.setContentsMargins(0, 0, 0, 0)
        ll.addWidget(self.table, 1)
        ll.addWidget(self.params)
        split = QSplitter(Qt.Vertical)
        split.addWidget(left)
        split.addWidget(self.preview)
        split.setStretchFactor(0, 3)
        split.setStretchFactor(1, 2)
        split.setSizes([380, 480])
        lay.addWidget(split, 1)
        self.setCentralWidget(central)
        self._selection_hooks()

    def _selection_hooks(self):
        sm = self.table.selectionModel()
        if sm is not None and not getattr(sm, "_vm_hooked", False):
            sm.selectionChanged.connect(lambda *_: self._selection_changed())
            sm.currentChanged.connect(lambda *_: self._selection_changed())
            sm._vm_hooked = True

    def _action(self, menu, text, slot, shortcut=None, tip=None, name=None):
        return self.make_action(menu, text, slot, shortcut, tip or "", name)

    def build_menus(self):
        """The menu bar and toolbar: one method per menu, so that other branches' entries merge."""
        f = self.build_muscles_file_menu()
        e = self.build_edit_menu()
        m = self.build_muscles_menu()
        mo = self.build_model_menu()
        h = self.build_help_menu()
        for menu in (f, e, m, mo, h):
            menu.setToolTipsVisible(True)
        self.build_toolbar()

    def build_muscles_file_menu(self):
        def fiber_type_entries(f):
            self.act_select_ft = self._action(f, "Select &Fiber Type Database...", self.select_fiber_type_db,
                                              None, "Use another fiber-type database (fiber types matched by name)")
            self.act_reload_ft = self._action(f, "Re&load Fiber Type Database", self.reload_fiber_type_db, None,
                                              "Read the fiber-type database file again (after editing it)")
        f = self.build_file_menu(fiber_type_entries)
        self.finish_file_menu(f)
        return f

    def build_edit_menu(self):
        mb = self.menuBar()
        S = QKeySequence.StandardKey
        e = mb.addMenu("&Edit")
        self.build_undo_actions(e)
        e.addSeparator()
        self.act_cut = self._action(e, "Cu&t Muscle", self.cut_muscles, S.Cut, "Cut the selected muscles")
        self.act_copy = self._action(e, "&Copy Muscle", self.copy_muscles, S.Copy,
                                     "Copy the selected muscles to the clipboard")
        self.act_paste = self._action(e, "&Paste Muscle", self.paste_muscles, S.Paste,
                                      "Paste the clipboard's muscles below the current row")
        e.addSeparator()
        self.act_add = self._action(e, "&Add Muscle", self.add_muscle, "Ctrl+Shift+M",
                                    "Insert a new muscle below the current row")
        self.act_delete = self._action(e, "&Delete Muscle", self.delete_muscles, "Ctrl+Del",
                                       "Delete the selected muscles")

        self.act_move_up = self._action(e, "Move Muscle &Up", lambda: self.move_muscle(-1), "Ctrl+Up",
                                        "Move the current muscle one row up")
        self.act_move_down = self._action(e, "Move Muscle Do&wn", lambda: self.move_muscle(1), "Ctrl+Down",
                                          "Move the current muscle one row down")
        e.addSeparator()
        self.act_comments = self._action(e, "Database &Comments…", self.edit_comments, None,
                                         "Edit the comments stored with the muscle database")
        return e

    def build_muscles_menu(self):
        mb = self.menuBar()
        m = mb.addMenu("&Muscles")
        self.act_import = self._action(m, "&Import Muscle…", self.import_muscle, None,
                                       "Copy a muscle of another database into the clipboard")
        self.act_distribute = self._action(m, "Manually &Distribute Unit PCSAs…", self.distribute, "Ctrl+D",
                                           "Edit the PCSA of each motor unit of the current muscle")
        ap = m.addMenu("&Apportion")
        self.act_ap_default = self._action(ap, "&Default (by recruitment rank)", lambda: self.apportion("default"),
                                           None, "Unit n gets P (R + n) / sum (R + i)")
        self.act_ap_geometric = self._action(ap, "&Geometric…", lambda: self.apportion("geometric"), None,
                                             "Each unit (1 + g) times the one before; asks for g")
        self.act_ap_equal = self._action(ap, "&Equal", lambda: self.apportion("equal"), None,
                                         "Every unit of a fiber type gets P / N")
        m.addSeparator()
        self.act_params = self._action(m, "&Fiber-Type Database Parameters…", self.show_fiber_type_params, None,
                                       "Every parameter of the fiber-type database: the specific tension "
                                       "and the tendon are changed here, the rest in vm-fibertypes")
        from .params import add_menu_entries
        add_menu_entries(self, m)
        return m

    def build_model_menu(self):
        mb = self.menuBar()
        mo = mb.addMenu("M&odel")
        rs = mo.addMenu("Set &Recruitment Strategy")
        self.strategy_group = QActionGroup(self)
        self.strategy_actions = {}
        for key, (label, _o) in RECRUITMENT.items():
            a = self._action(rs, label, lambda k=key: self.set_recruitment(k), None, helptexts.STRATEGIES[key],
                             name="strategy:" + key)
            a.setCheckable(True)
            a.setStatusTip(helptexts.STRATEGIES[key][:120])
            self.strategy_group.addAction(a)
            self.strategy_actions[key] = a
        rs.setToolTipsVisible(True)
        out = mo.addMenu("Additional &Outputs")
        self.output_actions = {}
        for key, label in OUTPUTS.items():
            a = self._action(out, label, lambda k=key: self.toggle_output(k), None, name="output:" + key)
            a.setCheckable(True)
            self.output_actions[key] = a
        mo.addSeparator()
        self.act_export = self._action(mo, "&Export Model…", self.export_model, "Ctrl+E",
                                       "Write the selected muscles as a runnable model file")
        self.act_export_fmu = self._action(mo, "Export as &FMU…", self.export_fmu, None,
                                           "Write one muscle as an FMI 2.0 co-simulation FMU")
        self.act_rebuild = self._action(mo, "Re&build Existing Model…", self.rebuild_model, None,
                                        "Regenerate the muscles of a model file or FMU from the current databases")
        self.act_preview = self._action(mo, "&Preview", self.show_preview, "F5",
                                        "Recompute the force-response preview")
        return mo

    def build_help_menu(self):
        S = QKeySequence.StandardKey
        h = self.menuBar().addMenu("&Help")
        self.act_help_window = self._action(h, "&Help on This Window", self.help_on_this_window, S.HelpContents,
                                            "The help page of the window you are in")
        h.addSeparator()
        self.act_help_props = self._action(h, "Muscle &Properties", self.help_properties, None,
                                           "Definition of every muscle property")
        self.act_help_apportion = self._action(h, "&Apportioning Methods", self.help_apportioning)
        self.act_help_strategies = self._action(h, "&Recruitment Strategies", self.help_strategies)
        self.act_help_equations = self._action(h, "Model &Equations", self.help_equations, None,
                                               "The equations of the muscle model")
        h.addSeparator()
        self.act_about = self._action(h, "&About", self.help_about)
        return h

    def build_toolbar(self):
        for a, short in ((self.act_add, "Add"), (self.act_delete, "Delete"), (self.act_copy, "Copy"),
                         (self.act_paste, "Paste"), (self.act_distribute, "Distribute units…"),
                         (self.act_export, "Export model…"), (self.act_open, "Open…")):
            a.setIconText(short)
        tb = self.addToolBar("Main")
        tb.setObjectName("main-toolbar")
        tb.setMovable(False)
        for a in (self.act_open, self.act_save, None, self.act_undo, self.act_redo, None, self.act_add,
                  self.act_delete, self.act_copy, self.act_paste, None, self.act_distribute, self.act_export):
            if a is None:
                tb.addSeparator()
            else:
                tb.addAction(a)

    # -------------------------------------------------------------- state
    def _size_columns(self):
        """The name column wide enough for names; every other column at least
        as wide as its header ('S (PCSA/units)' is what refusals call it)."""
        h = self.table.horizontalHeader()
        self.table.setColumnWidth(0, 170)
        for c in range(1, self.model.columnCount()):
            self.table.setColumnWidth(c, max(h.defaultSectionSize(), h.sectionSizeHint(c)))

    def _update_labels(self):
        ftp = self.mdb.fiber_type_db.path or self.mdb.fiber_type_path or "(none)"
        shown = self.mdb.fiber_type_path or ftp
        self.ft_label.setText(f"<b>Fiber type database:</b> {shown}")
        self.ft_label.setToolTip(f"{ftp}\nFile → Select Fiber Type Database to change it")
        if self.clipboard:
            names = ", ".join(m.name or "(unnamed)" for m in self.clipboard)
            src = f" (from {self.clipboard_source})" if self.clipboard_source else ""
            self.clip_label.setText(f"<b>Clipboard:</b> {names}{src}")
        else:
            self.clip_label.setText("<b>Clipboard:</b> (empty)")

    def _update_actions(self):
        key = self.mdb.recruitment
        for k, a in self.strategy_actions.items():
            a.setChecked(k == key)
        for k, a in self.output_actions.items():
            a.setChecked(k in self.mdb.outputs)
        self.act_paste.setEnabled(bool(self.clipboard))

    def _watch_fiber_type_file(self):
        files = self._watcher.files()
        if files:
            self._watcher.removePaths(files)
        p = self.mdb.fiber_type_db.path
        if p and os.path.isfile(p):
            self._watcher.addPath(str(p))

    def show_database(self, new: bool = False):
        """Labels, actions, the parameter strip and the preview (the table
        follows the document itself)."""
        self.update_title()
        self._update_labels()
        self._update_actions()
        self.params.refresh()
        if new:
            self._watch_fiber_type_file()
            if self.mdb.muscles:
                self.table.setCurrentIndex(self.model.index(0, 0))
        self.preview.request()

    def _document_changed(self, changes):
        self.show_database(new=any(c.kind == "reset" for c in changes))

    def run(self, command, labels=None) -> str | None:
        """Apply *command* and push it; None, or the refusal (shown in the status bar)."""
        err = super().run(command, labels)
        if err is None and command.message:
            self.statusBar().showMessage(command.message, 10000)
            self.prompts.info("Apportioning", command.message)
        return err

    def _commit_cell(self, row: int, key: str, text: str) -> str | None:
        if key.startswith("ft:"):
            ft = key[3:]
            try:
                P, N = parse_fraction_units(text, self.mdb.muscles[row].label, ft)
            except VMError as e:
                return self.refuse(self.refusal_text(e))
            cmd = C.SetAllocation(self.mdb, row, ft, P, None if N == -1 else N)
        else:
            cmd = C.SetMuscleField(self.mdb, row, key, text)
        return self.run(cmd)

    # ---------------------------------------------------------- selection
    def selected_rows(self) -> list[int]:
        sm = self.table.selectionModel()
        rows = sorted({i.row() for i in sm.selectedIndexes()}) if sm else []
        if not rows:
            cur = self.table.currentIndex()
            if cur.isValid():
                rows = [cur.row()]
        return [r for r in rows if r < len(self.mdb.muscles)]

    def current_row(self) -> int | None:
        rows = self.selected_rows()
        return rows[0] if rows else None

    def selected_fiber_types(self) -> list[str]:
        sm = self.table.selectionModel()
        cols = sorted({i.column() for i in sm.selectedIndexes()}) if sm else []
        return [ft for ft in (self.model.fiber_type_of(c) for c in cols) if ft]

    def select_rows(self, rows):
        from PySide6.QtCore import QItemSelection, QItemSelectionModel
        sel = QItemSelection()
        last = self.model.columnCount() - 1
        for r in rows:
            sel.select(self.model.index(r, 0), self.model.index(r, last))
        sm = self.table.selectionModel()
        if rows:
            sm.setCurrentIndex(self.model.index(rows[0], 0), QItemSelectionModel.NoUpdate)
        sm.select(sel, QItemSelectionModel.ClearAndSelect)

    def _selection_changed(self):
        self.preview.request()

    def closing(self):
        self.preview.shutdown()

    # ------------------------------------------------------------ model
    def set_recruitment(self, key):
        if key != self.mdb.recruitment:
            self.run(C.SetRecruitment(self.mdb, key))
        self._update_actions()
        if key == "intramuscular-fes":
            self.statusBar().showMessage("Intramuscular FES lumps each fiber type into one unit, whatever "
                                         "its number of units", 10000)

    def toggle_output(self, key):
        outs = list(self.mdb.outputs)
        if key in outs:
            outs.remove(key)
        else:
            outs.append(key)
        self.run(C.SetOutputs(self.mdb, outs))

    def export_model(self):
        return exporting.export_model(self)

    def export_fmu(self):
        return exporting.export_fmu(self)

    def rebuild_model(self):
        return exporting.rebuild_model(self)

    def show_preview(self):
        self.preview.request(immediate=True)

    def wait_for_idle(self, timeout: float = 60.0) -> bool:
        """Process events until the preview has drawn its newest result."""
        return self.preview.wait_for_idle(timeout)

    # ------------------------------------------------------------- help
    def show_help(self, key: str):
        """Show help topic *key* of :data:`helptexts.TOPICS` in its own window."""
        from .helpwindow import HelpWindow
        title, html = helptexts.TOPICS[key]
        w = self.help_windows.get(key)
        if w is None:
            w = self.help_windows[key] = HelpWindow(self, title, html() if callable(html) else html)
        w.show()
        w.raise_()
        return w

    def help_on_this_window(self):
        """F1: the page of the active window (the distribution window: apportioning)."""
        from PySide6.QtWidgets import QApplication
        from .distribution import ManualDistributionDialog
        active = QApplication.activeWindow()
        return self.show_help("apportioning" if isinstance(active, ManualDistributionDialog) else "properties")

    def help_properties(self):
        return self.show_help("properties")

    def help_apportioning(self):
        return self.show_help("apportioning")

    def help_strategies(self):
        return self.show_help("strategies")

    def help_equations(self):
        return self.show_help("equations")

    def help_about(self):
        return self.show_help("about")
