"""One document window for both apps.

:class:`DocumentWindow` owns a :class:`vm_core.document.Document` (the
database and its command stack, which tells the views what changed) and a
QUndoStack mirroring it; it carries new / open / save / save as / recent /
close / quit, the title with ``*``, the unsaved-changes question, Undo and
Redo, and :meth:`run`, which applies a core command and returns its refusal.

Every action made by :meth:`make_action` (and every button connected through
:meth:`committing`) commits the cell, field or comment being typed first, so
Ctrl+S saves what is on the screen.  Secondary windows
call :meth:`share_actions` so that every shortcut works wherever the focus is.

Refusals name fields as the window shows them: :attr:`field_labels` (a
:class:`~vm_gui.common.fieldlabels.FieldLabels`, set by the subclass from the
tables its headers come from) rewrites the core's messages; a secondary
window passes its own to :meth:`run`.

A subclass supplies ``APP_NAME`` (recent files), ``TITLE``, ``UNTITLED``,
``SAVE_SUGGESTION`` and the file rules: :meth:`new_database`,
:meth:`load_database`, :meth:`write_database`.
"""
from __future__ import annotations

import os

from PySide6.QtCore import Qt
from PySide6.QtGui import QAction, QKeySequence, QUndoStack
from PySide6.QtWidgets import (QAbstractItemDelegate, QAbstractItemView, QApplication, QLineEdit,
                               QMainWindow, QWidget)

from vm_core import shipped
from vm_core.document import Document
from vm_core.errors import VMError

from .fieldlabels import FieldLabels
from .prompts import PromptService
from .recent import RecentFiles
from .undo import CoreCommand

#: the toolbar's Undo / Redo: short labels, the command's text in the tooltip
SHORT_UNDO, SHORT_REDO = "Undo", "Redo"


def action_name(text: str) -> str:
    """Object name of an action from its menu text: '&Save As...' -> 'action_save_as'."""
    t = text.replace("&", "").replace("…", "").replace("...", "").strip().lower()
    return "action_" + "".join(c if c.isalnum() else "_" for c in t).strip("_").replace("__", "_")


def commit_view_editor(view: QAbstractItemView) -> bool:
    """Commit and close the cell editor open in *view*, as Enter would."""
    if view.state() != QAbstractItemView.EditingState:
        return False
    index = view.currentIndex()
    editor = view.indexWidget(index)
    if editor is None:
        return False
    delegate = view.itemDelegateForIndex(index) or view.itemDelegate()
    delegate.commitData.emit(editor)
    delegate.closeEditor.emit(editor, QAbstractItemDelegate.EndEditHint.NoHint)
    return True


class DocumentWindow(QMainWindow):
    APP_NAME = ""
    TITLE = ""
    UNTITLED = "Untitled"
    SAVE_SUGGESTION = "database.json"

    def __init__(self, db, prompts: PromptService | None = None, parent=None):
        super().__init__(parent)
        self.prompts = prompts if prompts is not None else PromptService(self)
        if getattr(self.prompts, "parent", None) is None:
            self.prompts.parent = self
        self.recent = RecentFiles(self.APP_NAME)
        self.document = Document(db)
        self.document.subscribe(self._document_changed)
        self.undo_stack = QUndoStack(self)
        self.undo_stack.cleanChanged.connect(self.update_title)
        self.undo_stack.indexChanged.connect(self._stack_moved)
        self.secondary_windows: list[QWidget] = []
        #: line edits whose text is an edit of the database (committed by every action)
        self.committing_line_edits: list[QLineEdit] = []
        #: the main window's names of the core's fields, for refusal messages
        self.field_labels = FieldLabels()

    # ------------------------------------------------------------ the database
    @property
    def db(self):
        return self.document.db

    def display_name(self) -> str:
        p = self.db.path
        return os.path.basename(p) if p else self.UNTITLED

    def update_title(self, *_) -> None:
        self.setWindowTitle(f"{self.display_name()}[*] \u2014 {self.TITLE}")
        self.setWindowModified(not self.undo_stack.isClean())

    def is_modified(self) -> bool:
        return not self.undo_stack.isClean()

    def _document_changed(self, changes) -> None:
        """Every change of the document (subclasses extend: labels, actions)."""

    def _stack_moved(self, *_) -> None:
        self.update_title()
        for a, short, verb in ((self.act_undo, SHORT_UNDO, self.undo_stack.undoText()),
                               (self.act_redo, SHORT_REDO, self.undo_stack.redoText())):
            a.setIconText(short)
            a.setToolTip(f"{short} {verb}" if verb else f"Nothing to {short.lower()}")
            a.setStatusTip(a.toolTip())

    def set_database(self, db) -> None:
        """Show *db*: a clean, empty stack; every view shows it anew."""
        self.undo_stack.clear()
        self.undo_stack.setClean()
        self.document.replace(db)
        self.update_title()
        report = getattr(db, "load_report", None)
        if report:
            self.prompts.warning("Opened with notes", "\n".join(report))

    # ----------------------------------------------------------------- edits
    def run(self, command, labels: FieldLabels | None = None) -> str | None:
        """Apply core *command* and push it; None on success, else the refusal
        (also shown in the status bar; the database is unchanged), naming the
        field as *labels* (default: :attr:`field_labels`) say the window shows it."""
        try:
            self.document.execute(command)
        except (VMError, ValueError, KeyError, IndexError, ArithmeticError) as e:
            return self.refuse(self.refusal_text(e, labels))
        self.undo_stack.push(CoreCommand(self.document, command))
        note = f" ({command.message})" if command.message else ""
        self.statusBar().showMessage(command.label + note, 8000)
        return None

    def refusal_text(self, e: BaseException, labels: FieldLabels | None = None) -> str:
        """The message of core refusal *e*, naming its field as the window does."""
        return (labels or self.field_labels).message(e)

    def refuse(self, message: str) -> str:
        self.statusBar().showMessage("Refused: " + message, 10000)
        return message

    def undo(self) -> None:
        self.undo_stack.undo()

    def redo(self) -> None:
        self.undo_stack.redo()

    # --------------------------------------------------------------- actions
    def make_action(self, menu, text, slot, shortcut=None, tip="", name=None) -> QAction:
        """An action in *menu* that commits the open editor, then calls *slot*."""
        a = QAction(text, self)
        if isinstance(shortcut, QKeySequence.StandardKey):
            a.setShortcuts(QKeySequence.keyBindings(shortcut))   # every platform binding
        elif shortcut is not None:
            a.setShortcut(QKeySequence(shortcut))
        if tip:
            a.setStatusTip(tip)
            a.setToolTip(tip)
        a.setObjectName(name or action_name(text))
        a.triggered.connect(self.committing(slot))
        if menu is not None:
            menu.addAction(a)
        return a

    def commit_pending_edit(self) -> bool:
        """Commit what the user is typing (a cell of any of this app's windows,
        a field such as the sarcomere length), as Enter would, before an
        action uses the database.  True when something was committed."""
        done = False
        for w in [self, *self.secondary_windows]:
            for v in w.findChildren(QAbstractItemView):
                done = commit_view_editor(v) or done
        for e in self.committing_line_edits:
            if e.isModified():
                e.setModified(False)
                e.editingFinished.emit()
                done = True
        return done

    def _triggered(self, slot) -> None:
        self.commit_pending_edit()
        slot()

    def committing(self, slot):
        """*slot* as a handler of a signal (an action's triggered, a button's
        clicked) that commits the open editor first, as every menu action does."""
        return lambda *_args: self._triggered(slot)

    def build_file_menu(self, extra=None):
        """File menu: New, Open, Open Recent, *extra(menu)*, Save, Save As, Close, Quit."""
        f = self.menuBar().addMenu("&File")
        f.setToolTipsVisible(True)
        self.act_new = self.make_action(f, "&New...", self.file_new, QKeySequence.New,
                                        f"Start a new {self.KIND}")
        self.act_open = self.make_action(f, "&Open...", self.file_open, QKeySequence.Open,
                                         f"Open a {self.KIND} (.json or original .mat)")
        self.recent_menu = f.addMenu("Open &Recent")
        self.recent_menu.setObjectName("menu_recent")
        self.recent_menu.aboutToShow.connect(self.fill_recent)
        self.fill_recent()
        f.addSeparator()
        if extra is not None:
            extra(f)
            f.addSeparator()
        self.act_save = self.make_action(f, "&Save", self.file_save, QKeySequence.Save, f"Save the {self.KIND}")
        self.act_save_as = self.make_action(f, "Save &As...", self.file_save_as, QKeySequence.SaveAs,
                                            "Save under a new name, as .json or original .mat")
        self.file_menu_tail = f
        return f

    def finish_file_menu(self, f) -> None:
        f.addSeparator()
        self.act_close = self.make_action(f, "&Close", self.file_close, QKeySequence.Close,
                                          "Close this database (an untitled one remains open)")
        self.act_quit = self.make_action(f, "&Quit", self.quit, "Ctrl+Q", f"Quit {self.APP_NAME}")

    def build_undo_actions(self, menu) -> None:
        self.act_undo = self.undo_stack.createUndoAction(self, "&Undo")
        self.act_undo.setShortcuts(QKeySequence.keyBindings(QKeySequence.Undo))
        self.act_undo.setObjectName("action_undo")
        self.act_redo = self.undo_stack.createRedoAction(self, "&Redo")
        self.act_redo.setShortcuts(QKeySequence.keyBindings(QKeySequence.Redo))
        self.act_redo.setObjectName("action_redo")
        for a in (self.act_undo, self.act_redo):
            # commit a cell being typed before undoing (the commit is then what is undone)
            a.triggered.disconnect()
            menu.addAction(a)
        self.act_undo.triggered.connect(lambda _c=False: (self.commit_pending_edit(), self.undo_stack.undo()))
        self.act_redo.triggered.connect(lambda _c=False: (self.commit_pending_edit(), self.undo_stack.redo()))
        self._stack_moved()

    def shared_actions(self) -> list[QAction]:
        """Every action of this window that has a shortcut."""
        return [a for a in self.findChildren(QAction) if not a.shortcut().isEmpty()]

    def share_actions(self, window: QWidget) -> None:
        """Make every shortcut of this window work in secondary *window* too."""
        for a in self.shared_actions():
            if a not in window.actions():
                window.addAction(a)
        if window not in self.secondary_windows:
            self.secondary_windows.append(window)

    def forget_window(self, window: QWidget) -> None:
        """Secondary *window* closed for good."""
        if window in self.secondary_windows:
            self.secondary_windows.remove(window)

    def fill_recent(self) -> None:
        self.recent_menu.clear()
        paths = self.recent.paths()
        for p in paths:
            a = self.recent_menu.addAction(p)
            a.setObjectName("action_recent_file")
            a.triggered.connect(lambda _c=False, p=p: self.open_recent(p))
        if not paths:
            a = self.recent_menu.addAction("(no recent files)")
            a.setEnabled(False)
        self.recent_menu.addSeparator()
        a = self.recent_menu.addAction("Clear Recent Files")
        a.setObjectName("action_clear_recent")
        a.triggered.connect(self.clear_recent)

    def clear_recent(self) -> None:
        self.recent.clear()
        self.fill_recent()
        self.statusBar().showMessage("Recent files cleared", 4000)

    # ------------------------------------------------------------------ files
    def maybe_save(self) -> bool:
        """Ask about unsaved changes; True when it is fine to go on."""
        self.commit_pending_edit()
        if not self.is_modified():
            return True
        answer = self.prompts.unsaved_changes(self.display_name())
        if answer == "save":
            return self.file_save()
        return answer == "discard"

    def folder(self) -> str:
        return os.path.dirname(self.db.path) if self.db.path else os.getcwd()

    def file_new(self) -> bool:
        if not self.maybe_save():
            return False
        db = self.new_database()
        if db is None:
            return False
        self.set_database(db)
        return True

    def file_open(self) -> bool:
        if not self.maybe_save():
            return False
        path = self.prompts.open_file(f"Open {self.KIND}", folder=self.folder())
        return bool(path) and self.open_path(path, ask=False)

    def open_recent(self, path: str) -> bool:
        if not os.path.exists(path):
            self.recent.remove(path)
            self.prompts.warning("Open Recent", f"{path} no longer exists; removed from the recent files")
            return False
        return self.open_path(path)

    def open_path(self, path: str, ask: bool = True) -> bool:
        """Open *path* (.json or original .mat); True when it opened."""
        if ask and not self.maybe_save():
            return False
        db = self.load_database(path)
        if db is None:
            self.statusBar().showMessage(f"Could not open {path}", 10000)
            return False
        if shipped.is_shipped(path):
            db.path = None
        else:
            self.recent.add(str(path))
        self.set_database(db)
        self.statusBar().showMessage(f"Opened {path}", 8000)
        return True

    def file_save(self) -> bool:
        self.commit_pending_edit()
        if not self.db.path or shipped.is_shipped(self.db.path):
            return self.file_save_as()
        return self.save_to(self.db.path)

    def file_save_as(self) -> bool:
        self.commit_pending_edit()
        suggested = self.db.path or os.path.join(os.getcwd(), self.SAVE_SUGGESTION)
        path = self.prompts.save_file(f"Save {self.KIND} as", suggested=suggested)
        return bool(path) and self.save_to(path)

    def save_to(self, path: str) -> bool:
        note = self.write_database(path)
        if note is None:
            return False
        self.undo_stack.setClean()
        self.recent.add(str(path))
        self.update_title()
        self.document.notify_reset()
        self.statusBar().showMessage(f"Saved {path}{note}", 10000)
        return True

    def file_close(self) -> bool:
        if not self.maybe_save():
            return False
        self.set_database(self.untitled_database())
        return True

    def closeEvent(self, event) -> None:
        if self.maybe_save():
            for w in list(self.secondary_windows):
                w.close()
            self.closing()
            event.accept()
        else:
            event.ignore()

    def closing(self) -> None:
        """The window closes (subclasses stop their workers)."""

    def quit(self) -> None:
        for w in QApplication.topLevelWidgets():
            if isinstance(w, type(self)) and w.isVisible() and w is not self:
                if not w.close():
                    return
        self.close()

    # ----------------------------------------------------- subclass file rules
    KIND = "database"

    def new_database(self):
        """Ask what to start from; the new database, or None when cancelled."""
        raise NotImplementedError

    def untitled_database(self):
        raise NotImplementedError

    def load_database(self, path):
        """Read *path*, asking what it needs; None when cancelled or unreadable (reported)."""
        raise NotImplementedError

    def write_database(self, path) -> str | None:
        """Check and write the database to *path*: a note for the status line
        ('' for none), or None when refused or cancelled (reported)."""
        raise NotImplementedError


def secondary_flags(widget: QWidget) -> None:
    """A secondary window: its own top-level window, not modal."""
    widget.setWindowFlag(Qt.Window, True)
