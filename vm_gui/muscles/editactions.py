"""Edit and Muscles menu actions of the muscle app: clipboard, add / delete /
move muscles, comments, import, apportioning, the distribution window and
vm-fibertypes.  A mixin of :class:`~vm_gui.muscles.window.MusclesWindow`.
"""
from __future__ import annotations

import os
import sys

from PySide6.QtCore import Qt

from vm_core import commands as C
from vm_core.errors import VMError
from vm_gui.common.prompts import DB_FILTER


class EditActions:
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
        # the rows as tab-separated text too, for spreadsheets
        from PySide6.QtGui import QGuiApplication
        heads = [self.model.headerData(c, Qt.Horizontal).replace("\n", " ") for c in range(self.model.columnCount())]
        lines = ["\t".join(heads)] + ["\t".join(self.model.text(r, self.model.column_key(c))
                                                for c in range(self.model.columnCount())) for r in rows]
        QGuiApplication.clipboard().setText("\n".join(lines) + "\n")
        self.statusBar().showMessage(f"Copied {len(rows)} muscle(s)", 5000)

    def cut_muscles(self):
        rows = self.selected_rows()
        if not rows:
            return
        self.copy_muscles()
        self.run(C.RemoveMuscles(self.mdb, rows, verb="Cut"))

    def paste_muscles(self):
        if not self.clipboard:
            self.statusBar().showMessage("The clipboard is empty", 5000)
            return
        muscles = self.map_pasted_fiber_types(self.clipboard)
        if muscles is None:
            return
        r = self.current_row()
        at = None if r is None else r + 1
        cmd = C.PasteMuscles(self.mdb, muscles, at)
        err = self.run(cmd)
        if err is not None:
            self.prompts.error("Cannot paste", err)
            return
        self.select_rows(cmd.new_indices)

    def map_pasted_fiber_types(self, muscles):
        """Copies of *muscles* on this database's fiber types: when they use
        fiber types it lacks, the mapping question that Open asks (SPEC 2.3)
        and the core's re-apportioning; None when cancelled or impossible."""
        from vm_core.fibertypes import FiberTypeDatabase
        from vm_core.muscles import MuscleDatabase
        incoming = MuscleDatabase(FiberTypeDatabase(), [m.copy() for m in muscles])
        here = self.mdb.fiber_type_db
        if not any(n not in here for n in incoming.used_names()):
            return incoming.muscles
        mapping = self.ask_mapping(incoming, here, "This muscle database's fiber-type database")
        if mapping is None:
            return None
        try:
            incoming.change_fiber_type_db(here, mapping, self.mdb.fiber_type_path)
        except VMError as e:
            self.prompts.error("Cannot paste", self.refusal_text(e))
            return None
        return incoming.muscles

    def add_muscle(self):
        r = self.current_row()
        cmd = C.AddMuscle(self.mdb, None, None if r is None else r + 1)
        if self.run(cmd) is None:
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
        if self.run(C.MoveMuscle(self.mdb, r, r + step)) is None:
            self.table.setCurrentIndex(self.model.index(r + step, col))
            return True
        return False

    def edit_comments(self):
        text = self.prompts.multiline_text("Database comments", "Comments stored with the muscle database:",
                                           self.mdb.comments)
        if text is None or text == self.mdb.comments:
            return False
        return self.run(C.SetDatabaseComment(self.mdb, text)) is None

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
        fts = self.mdb.fiber_types_to_apportion(rows, self.selected_fiber_types())
        g = 0.0
        if method == "geometric":
            ans = self.prompts.text("Geometric apportioning",
                                    "Fractional increase from one unit to the next (0.2 = 20 % larger):", "0.2")
            if ans is None:
                return False
            g = ans
        return self.run(C.ApplyMethod(self.mdb, rows, fts, method, g)) is None

    def distribute(self, row=None):
        from .distribution import ManualDistributionDialog
        if row is None:
            row = self.current_row()
        if row is None:
            self.statusBar().showMessage("Select a muscle first", 5000)
            return None
        d = ManualDistributionDialog(self, row)
        d.show()
        return d

    def show_fiber_type_params(self):
        from .params import FiberTypeParamsDialog
        d = FiberTypeParamsDialog(self)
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

