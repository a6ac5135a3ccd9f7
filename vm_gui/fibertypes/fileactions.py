"""The fiber-type editor's file rules: what New starts from, reading and
writing a database (refusing duplicate names), exporting the curves.

A mixin of :class:`~vm_gui.fibertypes.window.FiberTypesWindow`; New, Open,
Save, Recent, Close and Quit themselves are the common document window's
(:class:`vm_gui.common.docwindow.DocumentWindow`).
"""
from __future__ import annotations

import os

from vm_core import shipped
from vm_core.errors import VMError, ValidationError
from vm_core.fibertypes import FiberTypeDatabase
from vm_core.io import load_fiber_types
from vm_gui.common.plotexport import EXPORT_FILTER

NEW_TEMPLATES = {
    "Copy of the shipped feline database": shipped.FELINE,
    "Copy of the shipped human database": shipped.HUMAN,
    "Empty database": None,
}


class FileActions:
    """File rules of the main window."""

    def new_database(self):
        choice = self.prompts.item("New database", "Start the new fiber-type database from:",
                                   list(NEW_TEMPLATES), 0)
        if choice is None:
            return None
        name = NEW_TEMPLATES[choice]
        self.statusBar().showMessage(f"New database: {choice.lower()}", 6000)
        return shipped.open_untitled(name) if name else FiberTypeDatabase()

    def untitled_database(self):
        return shipped.open_untitled(shipped.FELINE)

    def load_database(self, path):
        try:
            return load_fiber_types(path)
        except (VMError, OSError, ValueError) as e:
            self.prompts.error("Cannot open", str(e))
            if isinstance(e, FileNotFoundError):
                self.recent.remove(os.path.abspath(path))
            return None

    def write_database(self, path) -> str | None:
        """Save to *path* (.json or .mat), refusing duplicate names."""
        try:
            self.db.check_names()
        except ValidationError as e:
            dup = ", ".join(repr(n) for n in e.value)
            self.prompts.error("Cannot save", f"Fiber type names must be unique; used more than once: {dup}.\n"
                               "Rename them, then save again.")
            self.statusBar().showMessage(f"Not saved: duplicate names {dup}", 10000)
            return None
        unnamed = sum(1 for ft in self.db.fiber_types if not ft.name)
        try:
            self.db.save(path)
        except (VMError, OSError, ValueError) as e:
            self.prompts.error("Cannot save", self.refusal_text(e))
            return None
        return f" ({unnamed} unnamed column{'s' if unnamed != 1 else ''} not saved)" if unnamed else ""

    # the names these actions had before the common document window
    def save(self) -> bool:
        return self.file_save()

    def save_as(self) -> bool:
        return self.file_save_as()

    def _folder(self) -> str:
        return self.folder()

    def export_curves(self) -> None:
        base = os.path.splitext(self.display_name())[0]
        path = self.prompts.save_file("Export curves", EXPORT_FILTER,
                                      os.path.join(self.folder(), f"{base}_curves.png"))
        if not path:
            return
        try:
            self.curves.export(path)
        except (OSError, ValueError) as e:
            self.prompts.error("Cannot export", str(e))
            return
        self.statusBar().showMessage(f"Curves exported to {path}", 6000)
