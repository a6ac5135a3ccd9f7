"""File actions of the muscle app: new, open (finding the fiber-type file and
matching fiber-type names), select / reload the fiber-type database, the save
checks and saving, close.  A mixin of :class:`~vm_gui.muscles.window.MusclesWindow`;
every question goes through ``self.prompts``.
"""
from __future__ import annotations

import os

from PySide6.QtCore import QTimer

import vm_core
from vm_core import commands as C
from vm_core import shipped
from vm_core.errors import FiberTypeFileNotFound, MappingError, VMError
from vm_core.muscles import MuscleDatabase
from vm_gui.common.prompts import DB_FILTER

SAVE_CHOICE_LABELS = {"rescale": "Rescale", "as-is": "Save as is", "cancel": "Cancel",
                      "continue": "Continue"}


class FileActions:
    # ------------------------------------------------------------ files
    def new_database(self):
        human, feline, other = ("Shipped human fiber types", "Shipped feline fiber types",
                                "Another fiber-type database file…")
        ans = self.prompts.item("New muscle database", "Fiber-type database for the new muscles:",
                                [human, feline, other], 0)
        if ans is None:
            return None
        if ans == other:
            p = self.prompts.open_file("Choose a fiber-type database", DB_FILTER)
            if not p:
                return None
        else:
            p = shipped.path(shipped.HUMAN if ans == human else shipped.FELINE)
        ftdb = self._read_fiber_types(p)
        if ftdb is None:
            return None
        self.statusBar().showMessage("New muscle database; Edit → Add Muscle to start", 8000)
        return MuscleDatabase(ftdb, [], fiber_type_path=str(ftdb.path or p))

    def untitled_database(self):
        return shipped.open_untitled(shipped.SAMPLE_MUSCLES)

    def load_database(self, path):
        return self.load_muscle_file(path, getattr(self, "_forced_fiber_types", None))

    def open_path(self, path, ask: bool = True, fiber_types=None) -> bool:
        """Open muscle database *path*; with *fiber_types* (a file), on that
        fiber-type database instead of the one it names (``--fiber-types``)."""
        self._forced_fiber_types = fiber_types
        try:
            return super().open_path(path, ask)
        finally:
            self._forced_fiber_types = None

    def _read_fiber_types(self, path):
        """The fiber-type database in *path*, or None (reported)."""
        try:
            ftdb = vm_core.load(path)
        except (VMError, OSError) as e:
            self.prompts.error("Cannot open the fiber-type database", str(e))
            return None
        if not isinstance(ftdb, vm_core.FiberTypeDatabase):
            self.prompts.error("Not a fiber-type database", f"{path} is not a fiber-type database")
            return None
        return ftdb

    def new_on_fiber_types(self, path) -> bool:
        """A new, empty muscle database on fiber-type database *path*."""
        ftdb = self._read_fiber_types(path)
        if ftdb is None:
            return False
        self.set_database(MuscleDatabase(ftdb, [], fiber_type_path=str(ftdb.path or path)))
        return True

    def open_path_checked(self, path):
        """Open Recent (the name this had before the common document window)."""
        return self.open_recent(path)

    def load_muscle_file(self, path, fiber_types=None) -> MuscleDatabase | None:
        """Load *path*, asking for its fiber-type file and a name mapping when
        needed (SPEC 2.3); *fiber_types* (a file) overrides the one it names.
        None when cancelled or unreadable (reported)."""
        try:
            try:
                if fiber_types:
                    forced = self._read_fiber_types(fiber_types)
                    if forced is None:
                        return None
                    mdb = vm_core.load(path, fiber_types=forced)
                else:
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

    def ask_mapping(self, mdb: MuscleDatabase, new_db, where: str = "The new fiber-type database") -> dict | None:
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
                                    f"{where} has no fiber type {n!r}. Use instead:", free)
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
        old = self.mdb.fiber_type_db
        if ftdb == old and os.path.abspath(str(ftdb.path or p)) == os.path.abspath(str(old.path or "")):
            self.statusBar().showMessage(f"{p} is unchanged: nothing to reload", 8000)
            return True
        mapping = self.ask_mapping(self.mdb, ftdb)
        if mapping is None:
            return False
        err = self.run(C.ChangeFiberTypeDatabase(self.mdb, ftdb, mapping, str(ftdb.path or p)))
        if err is None:
            self._watch_fiber_type_file()
        else:
            self.prompts.error("Fiber-type database not changed", err)
        return err is None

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
            names = dict(SAVE_CHOICE_LABELS, **{"as-is": f"{what.capitalize()} as is"})
            labels = [names[c] for c in iss.choices]
            ans = self.prompts.choice(f"Check before {what}", iss.message, labels,
                                      labels.index("Cancel") if "Rescale" not in labels else 0)
            choice = {v: k for k, v in names.items()}.get(ans, "cancel")
            if choice == "cancel":
                return False
            if choice == "rescale":        # the core's dispatch, as an undoable command
                cmd = C.ApplySaveChoice(self.mdb, iss, choice)
                if self.run(cmd) is not None or not cmd.go_on:
                    return False
            else:
                answered.add((iss.kind, iss.muscle, iss.fiber_type, iss.message))

    def write_database(self, path) -> str | None:
        if not self.confirm_checks(what="save"):
            self.statusBar().showMessage("Save cancelled", 5000)
            return None
        replace = False
        if str(path).lower().endswith(".mat"):
            # SPEC 6: a .mat muscle database names a .mat fiber-type database (the core's plan)
            from vm_core.io import mat_fiber_type_plan
            plan = mat_fiber_type_plan(self.mdb, path)
            if plan.conflict:
                if not self.prompts.question(
                        "Replace the fiber-type file?",
                        f"Saving as .mat writes a .mat copy of the fiber types as {plan.path}, and a different "
                        "file already has that name.\n\nReplace it?", default=False):
                    self.statusBar().showMessage("Save cancelled", 5000)
                    return None
                replace = True
        try:
            written = self.mdb.save(path, replace_fiber_types=replace)
        except (VMError, OSError) as e:
            self.prompts.error("Cannot save", self.refusal_text(e))
            return None
        skipped = len(self.mdb.muscles) - len(self.mdb.saved_muscles())
        note = f" ({skipped} unnamed row{'s' if skipped != 1 else ''} not saved)" if skipped else ""
        copies = list(written or [])[1:]
        if copies:
            note += "; fiber types written as " + ", ".join(copies)
        return note
