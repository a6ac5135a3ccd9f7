"""File operations of the fiber-type editor: new, open, save, recent, export.

A mixin of :class:`~vm_gui.fibertypes.window.FiberTypesWindow`; every
question goes through ``self.prompts``.
"""
from __future__ import annotations

import os

from PySide6.QtWidgets import QApplication

from vm_core import shipped
from vm_core.errors import VMError, ValidationError
from vm_core.fibertypes import FiberTypeDatabase
from vm_core.io import load_fiber_types
from vm_gui.common.plotexport import EXPORT_FILTER
from vm_gui.common.prompts import DB_FILTER, SAVE_FILTER

NEW_TEMPLATES = {
    "Copy of the shipped feline database": shipped.FELINE,
    "Copy of the shipped human database": shipped.HUMAN,
    "Empty database": None,
}


class FileActions:
    """File menu of the main window."""

    def maybe_save(self) -> bool:
        """Ask about unsaved changes; True when it is fine to go on."""
        if self.undo_stack.isClean():
            return True
        answer = self.prompts.unsaved_changes(self.display_name())
        if answer == "save":
            return self.save()
        return answer == "discard"

    def new_database(self) -> None:
        if not self.maybe_save():
            return
        choice = self.prompts.item("New database", "Start the new fiber-type database from:",
                                   list(NEW_TEMPLATES), 0)
        if choice is None:
            return
        name = NEW_TEMPLATES[choice]
        db = shipped.open_untitled(name) if name else FiberTypeDatabase()
        self.set_database(db)
        self.statusBar().showMessage(f"New database: {choice.lower()}", 6000)

    def open_database(self) -> None:
        if not self.maybe_save():
            return
        path = self.prompts.open_file("Open fiber-type database", DB_FILTER, self._folder())
        if path:
            self.open_path(path, ask=False)

    def open_path(self, path: str, ask: bool = True) -> bool:
        """Open *path* (.json or original .mat); True when it opened."""
        if ask and not self.maybe_save():
            return False
        try:
            db = load_fiber_types(path)
        except (VMError, OSError, ValueError) as e:
            self.prompts.error("Cannot open", str(e))
            self.statusBar().showMessage(f"Could not open {path}", 10000)
            if isinstance(e, FileNotFoundError):
                self.recent.remove(os.path.abspath(path))
            return False
        if shipped.is_shipped(path):
            db.path = None
        self.set_database(db)
        if db.path:
            self.recent.add(path)
        self.statusBar().showMessage(f"Opened {path}", 6000)
        if db.load_report:
            self.prompts.warning("Opened with notes", "\n".join(db.load_report))
        return True

    def _folder(self) -> str:
        return os.path.dirname(self.db.path) if self.db.path else os.getcwd()

    def save(self) -> bool:
        if not self.db.path or shipped.is_shipped(self.db.path):
            return self.save_as()
        return self.save_to(self.db.path)

    def save_as(self) -> bool:
        suggested = self.db.path or os.path.join(os.getcwd(), "fiber_types.json")
        path = self.prompts.save_file("Save fiber-type database as", SAVE_FILTER, suggested)
        if not path:
            return False
        return self.save_to(path)

    def save_to(self, path: str) -> bool:
        """Save to *path* (.json or .mat), refusing duplicate names."""
        try:
            self.db.check_names()
        except ValidationError as e:
            dup = ", ".join(repr(n) for n in e.value)
            self.prompts.error("Cannot save", f"Fiber type names must be unique; used more than once: {dup}.\n"
                               "Rename them, then save again.")
            self.statusBar().showMessage(f"Not saved: duplicate names {dup}", 10000)
            return False
        unnamed = sum(1 for ft in self.db.fiber_types if not ft.name)
        try:
            self.db.save(path)
        except (VMError, OSError, ValueError) as e:
            self.prompts.error("Cannot save", str(e))
            return False
        self.undo_stack.setClean()
        self.recent.add(path)
        self.refresh()
        note = f" ({unnamed} unnamed column{'s' if unnamed != 1 else ''} not saved)" if unnamed else ""
        self.statusBar().showMessage(f"Saved {path}{note}", 8000)
        return True

    def _fill_recent(self) -> None:
        self.recent_menu.clear()
        paths = self.recent.paths()
        for p in paths:
            a = self.recent_menu.addAction(p)
            a.setObjectName("action_recent_file")
            a.triggered.connect(lambda checked=False, p=p: self.open_path(p))
        if not paths:
            a = self.recent_menu.addAction("(no recent files)")
            a.setEnabled(False)
        self.recent_menu.addSeparator()
        a = self.recent_menu.addAction("Clear Recent Files")
        a.setObjectName("action_clear_recent")
        a.triggered.connect(self._clear_recent)

    def _clear_recent(self) -> None:
        self.recent.clear()
        self._fill_recent()
        self.statusBar().showMessage("Recent files cleared", 4000)

    def export_curves(self) -> None:
        base = os.path.splitext(self.display_name())[0]
        path = self.prompts.save_file("Export curves", EXPORT_FILTER,
                                      os.path.join(self._folder(), f"{base}_curves.png"))
        if not path:
            return
        try:
            self.curves.export(path)
        except (OSError, ValueError) as e:
            self.prompts.error("Cannot export", str(e))
            return
        self.statusBar().showMessage(f"Curves exported to {path}", 6000)

    def closeEvent(self, event) -> None:
        if self.maybe_save():
            for w in [self.coefficients_window, self.general_window, *self.help_windows.values()]:
                if w is not None:
                    w.close()
            event.accept()
        else:
            event.ignore()

    def quit(self) -> None:
        for w in QApplication.topLevelWidgets():
            if isinstance(w, type(self)) and w.isVisible() and w is not self:
                if not w.close():
                    return
        self.close()
