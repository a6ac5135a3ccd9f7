"""The fiber-type clipboard: copy, cut, paste, import (the original's Edit menu).

The clipboard is the app's own, not the system's; it remembers the
sarcomere length of the database a fiber type came from, so that pasting
into a database with another one asks whether to rescale its FL.
"""
from __future__ import annotations

import os
from dataclasses import dataclass

from vm_core import commands as C
from vm_core.errors import VMError
from vm_core.fibertypes import FiberType
from vm_core.io import load_fiber_types
from vm_gui.common.prompts import DB_FILTER

from .models import fmt


@dataclass
class Clipboard:
    """The app's own fiber-type clipboard (not the system clipboard)."""

    fiber_type: FiberType
    sarcomere_length: float
    source: str
    imported: bool = False



class ClipboardActions:
    """Copy / Cut / Paste / Import of the main window."""

    def _choose_fiber(self, title: str, label: str) -> int | None:
        if not self.db.fiber_types:
            self.statusBar().showMessage("The database has no fiber types", 6000)
            return None
        items = [f"{i + 1}: {ft.name or '(unnamed)'}" for i, ft in enumerate(self.db.fiber_types)]
        choice = self.prompts.item(title, label, items, self.current_column() or 0)
        return None if choice is None else items.index(choice)

    def copy_fiber_type(self) -> None:
        i = self._choose_fiber("Copy", "Copy which fiber type to the clipboard?")
        if i is None:
            return
        ft = self.db.fiber_types[i]
        self.clipboard = Clipboard(ft.copy(), self.db.general.sarcomere_length, ft.name or "(unnamed)")
        self.refresh()
        self.statusBar().showMessage(f"Copied {ft.label} to the clipboard", 6000)

    def cut_fiber_type(self) -> None:
        i = self._choose_fiber("Cut", "Cut which fiber type (moved to the clipboard)?")
        if i is None:
            return
        ft = self.db.fiber_types[i]
        self.clipboard = Clipboard(ft.copy(), self.db.general.sarcomere_length, ft.name or "(unnamed)")
        self.run(C.RemoveFiberType(self.db, i, verb="Cut"))

    def paste_fiber_type(self) -> None:
        if self.clipboard is None:
            self.statusBar().showMessage("The clipboard is empty: copy, cut or import a fiber type first", 8000)
            self.prompts.info("Paste", "The clipboard is empty: copy, cut or import a fiber type first.")
            return
        cb = self.clipboard
        options = ["As a new column"] + [f"Over column {i + 1}: {ft.name or '(unnamed)'}"
                                         for i, ft in enumerate(self.db.fiber_types)]
        choice = self.prompts.item("Paste", f"Paste {cb.source} where? (pasting over a column replaces "
                                   "all of its values)", options, 0)
        if choice is None:
            return
        index = None if choice == options[0] else options.index(choice) - 1
        from_sl = None
        here = self.db.general.sarcomere_length
        if cb.sarcomere_length != here:
            if self.prompts.question(
                    "Rescale force-length?",
                    f"{cb.source} comes from a database with optimal sarcomere length "
                    f"{fmt(cb.sarcomere_length)} um; this database's is {fmt(here)} um.\n\nRescale its "
                    "force-length curve (FL_omega) for this sarcomere length? (PE2 belongs to the "
                    "database and is not changed.)", default=True):
                from_sl = cb.sarcomere_length
        self.run(C.PasteFiberType(self.db, cb.fiber_type, index, from_sarcomere_length=from_sl,
                                  verb="Import" if cb.imported else "Paste"))

    def import_fiber_type(self) -> None:
        path = self.prompts.open_file("Import a fiber type from", DB_FILTER, self._folder())
        if not path:
            return
        try:
            other = load_fiber_types(path)
        except (VMError, OSError, ValueError) as e:
            self.prompts.error("Cannot import", str(e))
            return
        names = [ft.name for ft in other.fiber_types if ft.name]
        if not names:
            self.prompts.error("Cannot import", f"{path} holds no named fiber types")
            return
        name = self.prompts.item("Import", f"Copy which fiber type of {os.path.basename(path)} to the clipboard?",
                                 names, 0)
        if name is None:
            return
        self.clipboard = Clipboard(other[name].copy(), other.general.sarcomere_length,
                                   f"{name} (from {os.path.basename(path)}, "
                                   f"{fmt(other.general.sarcomere_length)} um)", imported=True)
        self.refresh()
        self.statusBar().showMessage(f"Imported {name} from {path} into the clipboard: Paste puts it in", 8000)
