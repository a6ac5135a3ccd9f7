"""The main window of vm-muscles (the original's BuildMuscles descriptor window).

A thin view over :mod:`vm_core`: the table shows a
:class:`~vm_core.muscles.MuscleDatabase`; every edit is a core command pushed
on a QUndoStack; every question goes through ``self.prompts``.
"""
from __future__ import annotations

import os
import subprocess
import sys

from PySide6.QtCore import QFileSystemWatcher, Qt, QTimer
from PySide6.QtGui import QAction, QActionGroup, QKeySequence, QUndoStack
from PySide6.QtWidgets import (QAbstractItemView, QFormLayout, QGroupBox, QHBoxLayout, QLabel,
                               QMainWindow, QPushButton, QSplitter, QTableView, QVBoxLayout, QWidget)

import vm_core
from vm_core import commands as C
from vm_core import shipped
from vm_core.errors import FiberTypeFileNotFound, MappingError, VMError
from vm_core.muscles import OUTPUTS, RECRUITMENT, MuscleDatabase, parse_fraction_units
from vm_gui.common.prompts import DB_FILTER, PromptService
from vm_gui.common.recent import RecentFiles
from vm_gui.common.undo import push

from . import exporting, helptexts
from .table import MuscleTableModel

APP_NAME = "vm-muscles"
TITLE_SUFFIX = "Virtual Muscle Muscles"

SAVE_CHOICE_LABELS = {"rescale": "Rescale", "as-is": "Save as is", "cancel": "Cancel",
                      "continue": "Continue"}


def _load_error_text(e: Exception) -> str:
    return str(e)


class MusclesWindow(QMainWindow):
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

    def __init__(self, mdb: MuscleDatabase | None = None, prompts: PromptService | None = None,
                 launcher=None):
        super().__init__()
        self.prompts = prompts if prompts is not None else PromptService(self)
        if self.prompts.parent is None:
            self.prompts.parent = self
        self.launcher = launcher if launcher is not None else (lambda argv: subprocess.Popen(argv))
        self.recent = RecentFiles(APP_NAME)
        self.clipboard: list = []
        self.clipboard_source = ""
        self.mdb = mdb if mdb is not None else shipped.open_untitled(shipped.SAMPLE_MUSCLES)
        self.undo_stack = QUndoStack(self)
        self.undo_stack.cleanChanged.connect(self._update_title)
        self.undo_stack.indexChanged.connect(lambda _i: self._update_actions())
        self._dialogs: list = []
        self._watcher = QFileSystemWatcher(self)
        self._watcher.fileChanged.connect(self._fiber_type_file_changed)

        self.model = MuscleTableModel(lambda: self.mdb, self._commit_cell, self)
        self._build_ui()
        self._build_menus()
        self._after_db_replaced()
        self.statusBar().showMessage("Ready")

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
        self.model.modelReset.connect(lambda: self.table.setColumnWidth(0, 170))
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
        a = QAction(text, self)
        if shortcut is not None:
            a.setShortcut(QKeySequence(shortcut))
        if tip:
            a.setStatusTip(tip)
            a.setToolTip(tip)
        a.triggered.connect(lambda _checked=False: slot())
        a.setObjectName(name or text)
        menu.addAction(a)
        return a

    def _build_menus(self):
        mb = self.menuBar()
        S = QKeySequence.StandardKey
        f = mb.addMenu("&File")
        self.act_new = self._action(f, "&New…", self.file_new, S.New,
                                    "New muscle database on a fiber-type database")
        self.act_open = self._action(f, "&Open…", self.file_open, S.Open,
                                     "Open a muscle database (.json or original .mat)")
        self.recent_menu = f.addMenu("Open &Recent")
        self.recent_menu.aboutToShow.connect(self._fill_recent)
        self._fill_recent()
        f.addSeparator()
        self.act_select_ft = self._action(f, "Select &Fiber Type Database…", self.select_fiber_type_db, None,
                                          "Use another fiber-type database (fiber types matched by name)")
        self.act_reload_ft = self._action(f, "Re&load Fiber Type Database", self.reload_fiber_type_db, None,
                                          "Read the fiber-type database file again (after editing it)")
        f.addSeparator()
        self.act_save = self._action(f, "&Save", self.file_save, S.Save, "Save the muscle database")
        self.act_save_as = self._action(f, "Save &As…", self.file_save_as, S.SaveAs,
                                        "Save under a new name, as .json or original .mat")
        f.addSeparator()
        self.act_close = self._action(f, "&Close", self.file_close, S.Close,
                                      "Close this database (an untitled sample remains open)")
        self.act_quit = self._action(f, "&Quit", self.close, S.Quit, "Quit vm-muscles")

        e = mb.addMenu("&Edit")
        self.act_undo = self.undo_stack.createUndoAction(self, "&Undo")
        self.act_undo.setShortcut(QKeySequence(S.Undo))
        self.act_redo = self.undo_stack.createRedoAction(self, "&Redo")
        self.act_redo.setShortcut(QKeySequence(S.Redo))
        e.addAction(self.act_undo)
        e.addAction(self.act_redo)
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
        self.act_params = self._action(m, "&Fiber-Type Database Parameters…", self.open_fiber_types_app, None,
                                       "Specific tension and tendon properties live in the fiber-type "
                                       "database: open it in vm-fibertypes")

        mo = mb.addMenu("M&odel")
        rs = mo.addMenu("Set &Recruitment Strategy")
        self.strategy_group = QActionGroup(self)
        self.strategy_actions = {}
        for key, (label, _o) in RECRUITMENT.items():
            a = QAction(label, self, checkable=True)
            a.setObjectName("strategy:" + key)
            a.setToolTip(helptexts.STRATEGIES[key])
            a.setStatusTip(helptexts.STRATEGIES[key][:120])
            a.triggered.connect(lambda _c=False, k=key: self.set_recruitment(k))
            self.strategy_group.addAction(a)
            rs.addAction(a)
            self.strategy_actions[key] = a
        rs.setToolTipsVisible(True)
        out = mo.addMenu("Additional &Outputs")
        self.output_actions = {}
        for key, label in OUTPUTS.items():
            a = QAction(label, self, checkable=True)
            a.setObjectName("output:" + key)
            a.triggered.connect(lambda _c=False, k=key: self.toggle_output(k))
            out.addAction(a)
            self.output_actions[key] = a
        mo.addSeparator()
        self.act_export = self._action(mo, "&Export Model…", self.export_model, "Ctrl+E",
                                       "Write the selected muscles as a runnable model file")
        self.act_rebuild = self._action(mo, "Re&build Existing Model…", self.rebuild_model, None,
                                        "Regenerate the muscles of a model file from the current databases")
        self.act_preview = self._action(mo, "&Preview", self.show_preview, "F5",
                                        "Recompute the force-response preview")

        h = mb.addMenu("&Help")
        self.act_help_props = self._action(h, "Muscle &Properties", self.help_properties, S.HelpContents,
                                           "Definition of every muscle property")
        self.act_help_apportion = self._action(h, "&Apportioning Methods", self.help_apportioning)
        self.act_help_strategies = self._action(h, "&Recruitment Strategies", self.help_strategies)
        self.act_about = self._action(h, "&About", self.help_about)
        for menu in (f, e, m, mo, h):
            menu.setToolTipsVisible(True)

    def _fill_recent(self):
        self.recent_menu.clear()
        paths = self.recent.paths()
        for p in paths:
            a = self.recent_menu.addAction(p)
            a.triggered.connect(lambda _c=False, p=p: self.open_path_checked(p))
        if not paths:
            a = self.recent_menu.addAction("(none)")
            a.setEnabled(False)

    # -------------------------------------------------------------- state
    def display_name(self) -> str:
        return os.path.basename(self.mdb.path) if self.mdb.path else "untitled.json"

    def _update_title(self, *_):
        self.setWindowTitle(f"{self.display_name()}[*] — {TITLE_SUFFIX}")
        self.setWindowModified(not self.undo_stack.isClean())

    def is_modified(self) -> bool:
        return not self.undo_stack.isClean()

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

    def _after_db_replaced(self):
        """A new database is shown: clean stack, fresh table, title, preview."""
        for d in list(self._dialogs):
            d.close()
        self._dialogs.clear()
        self.undo_stack.clear()
        self.undo_stack.setClean()
        self.model.reset_all()
        self._selection_hooks()
        self._update_title()
        self._update_labels()
        self._update_actions()
        self._watch_fiber_type_file()
        self.params.refresh()
        if self.mdb.muscles:
            self.table.setCurrentIndex(self.model.index(0, 0))
        self.preview.request()

    def _after_command(self, cmd=None):
        """Runs after every apply / undo / redo of a core command."""
        self.model.refresh()
        self._update_labels()
        self._update_actions()
        self.params.refresh()
        for d in list(self._dialogs):
            d.refresh()
        self.preview.request()

    def run(self, command) -> bool:
        """Apply *command* and push it; report a refusal in the status bar."""
        err = push(self.undo_stack, command, self._after_command)
        if err:
            self.statusBar().showMessage(err, 10000)
            return False
        self._after_command(command)
        if command.message:
            self.statusBar().showMessage(command.message, 10000)
            self.prompts.info("Apportioning", command.message)
        else:
            self.statusBar().showMessage(command.label, 5000)
        return True

    def _commit_cell(self, row: int, key: str, text: str) -> str | None:
        if key.startswith("ft:"):
            ft = key[3:]
            try:
                P, N = parse_fraction_units(text, self.mdb.muscles[row].label, ft)
            except VMError as e:
                self.statusBar().showMessage(str(e), 10000)
                return str(e)
            cmd = C.SetAllocation(self.mdb, row, ft, P, None if N == -1 else N)
        else:
            cmd = C.SetMuscleField(self.mdb, row, key, text)
        err = push(self.undo_stack, cmd, self._after_command)
        if err:
            self.statusBar().showMessage(err, 10000)
            return err
        self._after_command(cmd)
        self.statusBar().showMessage(cmd.message or cmd.label, 8000)
        if cmd.message:
            self.prompts.info("Apportioning", cmd.message)
        return None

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

    # ------------------------------------------------------------ files
    def maybe_save(self) -> bool:
        """Ask about unsaved changes; True when it is fine to go on."""
        if not self.is_modified():
            return True
        ans = self.prompts.unsaved_changes(self.display_name())
        if ans == "save":
            return self.file_save()
        return ans == "discard"

    def set_database(self, mdb: MuscleDatabase):
        self.mdb = mdb
        self._after_db_replaced()
        if mdb.load_report:
            self.prompts.info("Opened with notes", "\n".join(mdb.load_report))

    def file_new(self):
        if not self.maybe_save():
            return
        human, feline, other = ("Shipped human fiber types", "Shipped feline fiber types",
                                "Another fiber-type database file…")
        ans = self.prompts.item("New muscle database", "Fiber-type database for the new muscles:",
                                [human, feline, other], 0)
        if ans is None:
            return
        if ans == other:
            p = self.prompts.open_file("Choose a fiber-type database", DB_FILTER)
            if not p:
                return
        else:
            p = shipped.path(shipped.HUMAN if ans == human else shipped.FELINE)
        try:
            ftdb = vm_core.load(p)
        except (VMError, OSError) as e:
            self.prompts.error("Cannot open the fiber-type database", str(e))
            return
        if not isinstance(ftdb, vm_core.FiberTypeDatabase):
            self.prompts.error("Not a fiber-type database", f"{p} is a muscle database")
            return
        mdb = MuscleDatabase(ftdb, [], fiber_type_path=str(ftdb.path or p))
        self.set_database(mdb)
        self.statusBar().showMessage("New muscle database; Edit → Add Muscle to start", 8000)

    def file_open(self):
        if not self.maybe_save():
            return
        p = self.prompts.open_file("Open muscle database", DB_FILTER)
        if p:
            self.open_path(p)

    def open_path_checked(self, path):
        if self.maybe_save():
            self.open_path(path)

    def load_muscle_file(self, path) -> MuscleDatabase | None:
        """Load *path*, asking for its fiber-type file and a name mapping when
        needed (SPEC 2.3).  None when cancelled or unreadable (reported)."""
        try:
            try:
                mdb = vm_core.load(path)
            except FiberTypeFileNotFound as e:
                self.prompts.warning("Fiber-type database not found", str(e) + "\nPlease choose it.")
                ft = self.prompts.open_file("Find the fiber-type database", DB_FILTER,
                                            os.path.dirname(os.path.abspath(path)))
                if not ft:
                    return None
                ftdb = vm_core.load(ft)
                if not isinstance(ftdb, vm_core.FiberTypeDatabase):
                    self.prompts.error("Not a fiber-type database", f"{ft} is not a fiber-type database")
                    return None
                mdb = vm_core.load(path, fiber_types=ftdb)
            if not isinstance(mdb, MuscleDatabase):
                self.prompts.error("Not a muscle database", f"{path} is a fiber-type database; open it in "
                                                           "vm-fibertypes")
                return None
            # fiber types matched by name; ask for the ones the file lacks
            ftdb = mdb.fiber_type_db
            mapping = self.ask_mapping(mdb, ftdb)
            if mapping is None:
                return None
            if mapping:
                report = list(mdb.load_report)
                mdb.change_fiber_type_db(ftdb, mapping, mdb.fiber_type_path)
                mdb.load_report = report + [f"fiber type {a!r} now uses {b!r}" for a, b in mapping.items()]
        except (VMError, OSError) as e:
            self.prompts.error("Cannot open", str(e))
            return None
        return mdb

    def open_path(self, path) -> bool:
        mdb = self.load_muscle_file(path)
        if mdb is None:
            return False
        self.recent.add(str(path))
        self.set_database(mdb)
        self.statusBar().showMessage(f"Opened {path}", 8000)
        return True

    def ask_mapping(self, mdb: MuscleDatabase, new_db) -> dict | None:
        """Map each used fiber type that *new_db* lacks; {} when none is
        missing, None when cancelled or impossible (reported)."""
        try:
            missing, available = mdb.mapping_needed(new_db)
        except MappingError as e:
            self.prompts.error("Fiber types cannot be matched", str(e))
            return None
        mapping = {}
        free = list(available)
        for n in missing:
            ans = self.prompts.item("Match fiber types",
                                    f"The new fiber-type database has no fiber type {n!r}. Use instead:", free)
            if ans is None:
                return None
            mapping[n] = ans
            free.remove(ans)
        return mapping

    def select_fiber_type_db(self, path=None):
        p = path or self.prompts.open_file("Select fiber-type database", DB_FILTER)
        if not p:
            return False
        try:
            ftdb = vm_core.load(p)
        except (VMError, OSError) as e:
            self.prompts.error("Cannot open the fiber-type database", str(e))
            return False
        if not isinstance(ftdb, vm_core.FiberTypeDatabase):
            self.prompts.error("Not a fiber-type database", f"{p} is a muscle database")
            return False
        mapping = self.ask_mapping(self.mdb, ftdb)
        if mapping is None:
            return False
        ok = self.run(C.ChangeFiberTypeDatabase(self.mdb, ftdb, mapping, str(ftdb.path or p)))
        if ok:
            self._watch_fiber_type_file()
        else:
            self.prompts.error("Fiber-type database not changed", self.statusBar().currentMessage())
        return ok

    def reload_fiber_type_db(self):
        p = self.mdb.fiber_type_db.path
        if not p or not os.path.isfile(p):
            self.prompts.warning("Reload", "The fiber-type database has no file to reload")
            return False
        return self.select_fiber_type_db(p)

    def _fiber_type_file_changed(self, path):
        # vm-fibertypes saved the database: follow it (undoable), keep watching
        QTimer.singleShot(200, self._reload_after_external_change)

    def _reload_after_external_change(self):
        p = self.mdb.fiber_type_db.path
        if p and os.path.isfile(p):
            self.statusBar().showMessage(f"{p} changed on disk: reloading", 5000)
            self.select_fiber_type_db(p)
        self._watch_fiber_type_file()

    def confirm_checks(self, indices=None, what="save") -> bool:
        """Walk the save checks of SPEC 2.2, applying the user's choices
        (rescales are undoable commands).  False when cancelled."""
        answered = set()
        while True:
            issues = [i for i in self.mdb.save_issues(indices)
                      if (i.kind, i.muscle, i.fiber_type, i.message) not in answered]
            if not issues:
                return True
            iss = issues[0]
            if iss.choices == ("cancel",):
                self.prompts.error(f"Cannot {what}", iss.message)
                return False
            labels = [SAVE_CHOICE_LABELS[c] for c in iss.choices]
            ans = self.prompts.choice(f"Check before {what}", iss.message, labels,
                                      labels.index("Cancel") if "Rescale" not in labels else 0)
            choice = {v: k for k, v in SAVE_CHOICE_LABELS.items()}.get(ans, "cancel")
            if choice == "cancel":
                return False
            if choice == "rescale":
                cmd = (C.RescaleFractions(self.mdb, iss.muscle) if iss.kind == "fractions"
                       else C.RescaleUnits(self.mdb, iss.muscle, iss.fiber_type))
                if not self.run(cmd):
                    return False
            else:
                answered.add((iss.kind, iss.muscle, iss.fiber_type, iss.message))

    def file_save(self) -> bool:
        if not self.mdb.path or shipped.is_shipped(self.mdb.path):
            return self.file_save_as()
        return self.save_to(self.mdb.path)

    def file_save_as(self) -> bool:
        suggested = self.mdb.path or os.path.join(os.getcwd(), "muscles.json")
        p = self.prompts.save_file("Save muscle database as", suggested=suggested)
        if not p:
            return False
        return self.save_to(p)

    def save_to(self, path) -> bool:
        if not self.confirm_checks(what="save"):
            self.statusBar().showMessage("Save cancelled", 5000)
            return False
        try:
            self.mdb.save(path)
        except (VMError, OSError) as e:
            self.prompts.error("Cannot save", str(e))
            return False
        self.undo_stack.setClean()
        self.recent.add(str(path))
        self._update_title()
        self._update_labels()
        skipped = len(self.mdb.muscles) - len(self.mdb.saved_muscles())
        note = f" ({skipped} unnamed row{'s' if skipped != 1 else ''} not saved)" if skipped else ""
        self.statusBar().showMessage(f"Saved {path}{note}", 8000)
        return True

    def file_close(self):
        if not self.maybe_save():
            return False
        self.set_database(shipped.open_untitled(shipped.SAMPLE_MUSCLES))
        return True

    def closeEvent(self, event):
        if self.maybe_save():
            self.preview.shutdown()
            for d in list(self._dialogs):
                d.close()
            event.accept()
        else:
            event.ignore()

    # ------------------------------------------------------------- edit
    def set_clipboard(self, muscles, source: str = ""):
        """Put copies of *muscles* in the clipboard (shown in the clipboard line)."""
        self.clipboard = [m.copy() for m in muscles]
        self.clipboard_source = source
        self._update_labels()
        self._update_actions()

    def copy_muscles(self):
        rows = self.selected_rows()
        if not rows:
            self.statusBar().showMessage("Select the muscles to copy", 5000)
            return
        self.set_clipboard([self.mdb.muscles[r] for r in rows], self.display_name())
        self.statusBar().showMessage(f"Copied {len(rows)} muscle(s)", 5000)

    def cut_muscles(self):
        rows = self.selected_rows()
        if not rows:
            return
        self.copy_muscles()
        self.run(C.RemoveMuscles(self.mdb, rows))

    def paste_muscles(self):
        if not self.clipboard:
            self.statusBar().showMessage("The clipboard is empty", 5000)
            return
        r = self.current_row()
        at = None if r is None else r + 1
        cmd = C.PasteMuscles(self.mdb, self.clipboard, at)
        if not self.run(cmd):
            self.prompts.error("Cannot paste", self.statusBar().currentMessage())
            return
        self.select_rows(cmd.new_indices)

    def add_muscle(self):
        r = self.current_row()
        cmd = C.AddMuscle(self.mdb, None, None if r is None else r + 1)
        if self.run(cmd):
            self.table.setCurrentIndex(self.model.index(cmd.new_index, 0))

    def delete_muscles(self):
        rows = self.selected_rows()
        if rows:
            self.run(C.RemoveMuscles(self.mdb, rows))

    def move_muscle(self, step: int):
        r = self.current_row()
        if r is None or not 0 <= r + step < len(self.mdb.muscles):
            return False
        col = max(self.table.currentIndex().column(), 0)
        if self.run(C.MoveMuscle(self.mdb, r, r + step)):
            self.table.setCurrentIndex(self.model.index(r + step, col))
            return True
        return False

    def edit_comments(self):
        text = self.prompts.text("Database comments", "Comments stored with the muscle database:",
                                 self.mdb.comments)
        if text is None or text == self.mdb.comments:
            return False
        return self.run(C.SetDatabaseComment(self.mdb, text))

    # ---------------------------------------------------------- muscles
    def import_muscle(self):
        p = self.prompts.open_file("Import muscle from", DB_FILTER)
        if not p:
            return False
        other = self.load_muscle_file(p)
        if other is None:
            return False
        names = [m.name for m in other.muscles if m.name]
        if not names:
            self.prompts.warning("Import muscle", f"{p} has no named muscles")
            return False
        ans = self.prompts.item("Import muscle", "Muscle to copy into the clipboard:", names)
        if ans is None:
            return False
        self.set_clipboard([other[ans]], os.path.basename(p))
        self.statusBar().showMessage(f"{ans} is in the clipboard: Edit → Paste to insert it", 8000)
        return True

    def apportion(self, method: str):
        rows = self.selected_rows()
        if not rows:
            self.statusBar().showMessage("Select the muscles to apportion", 5000)
            return False
        fts = self.selected_fiber_types()
        if not fts:
            fts = [ft for ft in self.mdb.columns() if any(self.mdb.muscles[r].allocation(ft).used for r in rows)]
        g = 0.0
        if method == "geometric":
            ans = self.prompts.text("Geometric apportioning",
                                    "Fractional increase from one unit to the next (0.2 = 20 % larger):", "0.2")
            if ans is None:
                return False
            g = ans
        return self.run(C.ApplyMethod(self.mdb, rows, fts, method, g))

    def distribute(self, row=None):
        from .distribution import ManualDistributionDialog
        if row is None:
            row = self.current_row()
        if row is None:
            self.statusBar().showMessage("Select a muscle first", 5000)
            return None
        d = ManualDistributionDialog(self, row)
        self._dialogs.append(d)
        d.finished.connect(lambda _r, d=d: self._dialogs.remove(d) if d in self._dialogs else None)
        d.show()
        return d

    def fibertypes_command(self) -> list[str]:
        p = self.mdb.fiber_type_db.path or ""
        argv = [sys.executable, "-m", "vm_gui.fibertypes.app"]
        return argv + ([str(p)] if p else [])

    def open_fiber_types_app(self):
        argv = self.fibertypes_command()
        try:
            self.launcher(argv)
        except OSError as e:
            self.prompts.error("Cannot start vm-fibertypes", str(e))
            return False
        self.statusBar().showMessage("Opened the fiber-type database in vm-fibertypes; saving it there "
                                     "updates F0 here", 8000)
        return True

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

    def rebuild_model(self):
        return exporting.rebuild_model(self)

    def show_preview(self):
        self.preview.request(immediate=True)

    def wait_for_idle(self, timeout: float = 60.0) -> bool:
        """Process events until the preview has drawn its newest result."""
        return self.preview.wait_for_idle(timeout)

    # ------------------------------------------------------------- help
    def help_properties(self):
        self.prompts.info("Muscle properties", helptexts.PROPERTIES)

    def help_apportioning(self):
        self.prompts.info("Apportioning methods", helptexts.APPORTIONING)

    def help_strategies(self):
        self.prompts.info("Recruitment strategies", helptexts.strategies_html())

    def help_about(self):
        self.prompts.info("About vm-muscles", helptexts.ABOUT + f"<p>Version {vm_core.__version__}</p>")
