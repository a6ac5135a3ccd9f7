"""Undoable edits of the databases, free of Qt.

Every edit is a :class:`Command` with a human label ("Set L0 of Brachialis
to 13 cm").  ``redo()`` applies it (raising :class:`~vm_core.errors.ValidationError`
and leaving the database untouched when the edit is refused), ``undo()``
restores the stored values from before: rescales are undone by restoring,
never by an inverse rule.  :class:`CommandStack` is a small Qt-free stack;
the apps wrap commands in ``QUndoCommand`` (apply first, then push).
"""
from __future__ import annotations

import copy

from .fibertypes import (FIELD_LABELS, FIELD_UNITS, GENERAL_LABELS, GENERAL_UNITS, FiberType,
                         FiberTypeDatabase)
from .naming import unique_name
from .muscles import (MUSCLE_LABELS, MUSCLE_UNITS, OUTPUTS, RECRUITMENT, Muscle, MuscleDatabase)


def _fmt(value, unit: str = "") -> str:
    if isinstance(value, float):
        s = f"{value:.6g}"
    else:
        s = str(value)
    return f"{s} {unit}".strip()


class Command:
    """Base class: subclasses implement :meth:`_do` and set :attr:`label`.

    The database's state is snapshotted before the first application and
    restored by :meth:`undo`; :meth:`redo` after an undo restores the state
    reached the first time, so redo is exact too.
    """

    label = "Edit"

    def __init__(self, db):
        self.db = db
        self._before = None
        self._after = None
        #: a note for the user produced while applying (e.g. a fallback), or None
        self.message: str | None = None

    @property
    def applied(self) -> bool:
        return self._after is not None

    def _snapshot(self):
        return copy.deepcopy(self.db.get_state(), memo=self._memo())

    def _memo(self) -> dict:
        # keep the fiber-type database object of a muscle database by reference
        ft = getattr(self.db, "fiber_type_db", None)
        return {} if ft is None else {id(ft): ft}

    def _restore(self, state) -> None:
        self.db.set_state(copy.deepcopy(state, memo=self._memo_for(state)))

    @staticmethod
    def _memo_for(state) -> dict:
        ft = state.get("fiber_type_db") if isinstance(state, dict) else None
        return {} if ft is None else {id(ft): ft}

    def redo(self) -> None:
        if self._after is not None:
            self._restore(self._after)
            return
        before = self._snapshot()
        try:
            result = self._do()
        except BaseException:
            self._restore(before)
            raise
        if isinstance(result, str):
            self.message = result
        self._before = before
        self._after = self._snapshot()
        self._relabel()

    def _relabel(self) -> None:
        """After the first application: say what was stored (e.g. V0.5 -1 for
        an entry of 1, the default L0T for an empty entry).  Subclasses override."""

    def undo(self) -> None:
        if self._before is None:
            raise RuntimeError("undo of a command that was never applied")
        self._restore(self._before)

    def _do(self):  # pragma: no cover - abstract
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"<{type(self).__name__}: {self.label}>"


class CommandStack:
    """A Qt-free undo stack (the apps use QUndoStack instead)."""

    def __init__(self):
        self._done: list[Command] = []
        self._undone: list[Command] = []
        self._clean = 0

    def push(self, cmd: Command) -> Command:
        if not cmd.applied:
            cmd.redo()
        self._done.append(cmd)
        self._undone.clear()
        if self._clean > len(self._done):
            self._clean = -1
        return cmd

    def undo(self) -> bool:
        if not self._done:
            return False
        cmd = self._done.pop()
        cmd.undo()
        self._undone.append(cmd)
        return True

    def redo(self) -> bool:
        if not self._undone:
            return False
        cmd = self._undone.pop()
        cmd.redo()
        self._done.append(cmd)
        return True

    def can_undo(self) -> bool:
        return bool(self._done)

    def can_redo(self) -> bool:
        return bool(self._undone)

    def set_clean(self) -> None:
        self._clean = len(self._done)

    def is_clean(self) -> bool:
        return self._clean == len(self._done)

    def __len__(self) -> int:
        return len(self._done)


# ---------------------------------------------------------------------------
# Fiber-type database commands
# ---------------------------------------------------------------------------

def _ft_name(db: FiberTypeDatabase, index: int) -> str:
    n = db.fiber_types[index].name
    return n if n else f"column {index + 1}"


class SetFiberField(Command):
    """Set one field of fiber type *index* (no rescaling; see SetV05/SetF05)."""

    def __init__(self, db: FiberTypeDatabase, index: int, attr: str, value):
        super().__init__(db)
        self.index, self.attr, self.value = index, attr, value
        self.label = (f"Set {FIELD_LABELS.get(attr, attr)} of {_ft_name(db, index)} to "
                      f"{_fmt(value, FIELD_UNITS.get(attr, ''))}")

    def _do(self):
        self.db.fiber_types[self.index].set(self.attr, self.value)

    def _relabel(self):
        stored = getattr(self.db.fiber_types[self.index], self.attr)
        self.label = (f"Set {FIELD_LABELS.get(self.attr, self.attr)} of {_ft_name(self.db, self.index)} to "
                      f"{_fmt(stored, FIELD_UNITS.get(self.attr, ''))}")


class SetV05(Command):
    """Change V0.5 with its rescaling rule (SPEC 1.3)."""

    def __init__(self, db: FiberTypeDatabase, index: int, value, scale_f05: bool = False):
        super().__init__(db)
        self.index, self.value, self.scale_f05 = index, value, scale_f05
        extra = ", scaling f0.5 and Tf1..Tf4" if scale_f05 else ""
        self.label = f"Set V0.5 of {_ft_name(db, index)} to {_fmt(value, 'L0/s')}{extra}"

    def _do(self):
        self.db.fiber_types[self.index].set_v05(self.value, scale_f05=self.scale_f05)

    def _relabel(self):
        extra = ", scaling f0.5 and Tf1..Tf4" if self.scale_f05 else ""
        stored = self.db.fiber_types[self.index].v05
        self.label = f"Set V0.5 of {_ft_name(self.db, self.index)} to {_fmt(stored, 'L0/s')}{extra}"


class SetF05(Command):
    """Change f0.5 with one of its three outcomes (SPEC 1.3)."""

    def __init__(self, db: FiberTypeDatabase, index: int, value, scale: str = "time-constants"):
        super().__init__(db)
        self.index, self.value, self.scale = index, value, scale
        extra = {"time-constants": ", rescaling Tf1..Tf4", "time-constants-and-v05":
                 ", rescaling Tf1..Tf4 and V0.5", "none": ""}.get(scale, "")
        self.label = f"Set f0.5 of {_ft_name(db, index)} to {_fmt(value, 'pps')}{extra}"

    def _do(self):
        self.db.fiber_types[self.index].set_f05(self.value, scale=self.scale)


class SetGeneralParameter(Command):
    """Set one general parameter of a fiber-type database."""

    def __init__(self, db: FiberTypeDatabase, attr: str, value):
        super().__init__(db)
        self.attr, self.value = attr, value
        self.label = f"Set {GENERAL_LABELS.get(attr, attr)} to {_fmt(value, GENERAL_UNITS.get(attr, ''))}"

    def _do(self):
        self.db.general.set(self.attr, self.value)

    def _relabel(self):
        self.label = (f"Set {GENERAL_LABELS.get(self.attr, self.attr)} to "
                      f"{_fmt(getattr(self.db.general, self.attr), GENERAL_UNITS.get(self.attr, ''))}")


class SetSarcomereLength(Command):
    """Change the optimal sarcomere length, rescaling FL and PE2 or not."""

    def __init__(self, db: FiberTypeDatabase, value, rescale: bool = True):
        super().__init__(db)
        self.value, self.rescale = value, rescale
        self.label = f"Set sarcomere length to {_fmt(value, 'um')}" + (", rescaling FL and PE2" if rescale else "")

    def _do(self):
        self.db.set_sarcomere_length(self.value, rescale=self.rescale)


class SetDatabaseComment(Command):
    def __init__(self, db, text: str):
        super().__init__(db)
        self.text = text
        self.label = "Edit database comments"

    def _do(self):
        if isinstance(self.db, FiberTypeDatabase):
            self.db.general.comments = str(self.text)
        else:
            self.db.comments = str(self.text)


class AddFiberType(Command):
    """Append a copy of fiber type *source* under a new unique name."""

    def __init__(self, db: FiberTypeDatabase, source: int | None = None, name: str | None = None):
        super().__init__(db)
        self.source, self.name = source, name
        src = _ft_name(db, source) if source is not None and db.fiber_types else "a new fiber type"
        self.label = f"Add fiber type (copy of {src})"

    def _do(self):
        self.new = self.db.add_copy(self.source, self.name)


class RemoveFiberType(Command):
    def __init__(self, db: FiberTypeDatabase, index: int, verb: str = "Delete"):
        super().__init__(db)
        self.index = index
        self.label = f"{verb} fiber type {_ft_name(db, index)}"

    def _do(self):
        del self.db.fiber_types[self.index]


class MoveFiberType(Command):
    def __init__(self, db: FiberTypeDatabase, index: int, new_index: int):
        super().__init__(db)
        self.index, self.new_index = index, new_index
        self.label = f"Move fiber type {_ft_name(db, index)} to column {new_index + 1}"

    def _do(self):
        ft = self.db.fiber_types.pop(self.index)
        self.db.fiber_types.insert(self.new_index, ft)


class PasteFiberType(Command):
    """Paste (or import) a fiber type: overwrite column *index*, or append it
    as a new column when *index* is None (renamed if its name is taken).
    With *from_sarcomere_length* set, its FL_omega is rescaled from that
    sarcomere length to this database's (an import with rescaling)."""

    def __init__(self, db: FiberTypeDatabase, fiber_type: FiberType, index: int | None = None,
                 from_sarcomere_length: float | None = None, verb: str = "Paste"):
        super().__init__(db)
        self.fiber_type = fiber_type.copy()
        self.index, self.from_sl = index, from_sarcomere_length
        where = "as a new column" if index is None else f"over {_ft_name(db, index)}"
        rs = ", rescaling FL" if from_sarcomere_length is not None else ""
        self.label = f"{verb} fiber type {fiber_type.name or '(unnamed)'} {where}{rs}"

    def _do(self):
        ft = self.fiber_type.copy()
        if self.from_sl is not None:
            ft.rescale_fl_for_sarcomere(self.from_sl, self.db.general.sarcomere_length)
        if self.index is None:
            from .limits import MAX_FIBER_TYPES, check_room
            check_room("fiber-type database", "fiber types", len(self.db.fiber_types), 1, MAX_FIBER_TYPES)
            ft.name = self.db.unique_name(ft.name)
            self.db.fiber_types.append(ft)
        else:
            others = [f.name for i, f in enumerate(self.db.fiber_types) if i != self.index]
            ft.name = unique_name(ft.name, others)
            self.db.fiber_types[self.index] = ft


# ---------------------------------------------------------------------------
# Muscle database commands
# ---------------------------------------------------------------------------

def _m_name(mdb: MuscleDatabase, i: int) -> str:
    n = mdb.muscles[i].name
    return n if n else f"row {i + 1}"


class SetMuscleField(Command):
    def __init__(self, mdb: MuscleDatabase, i: int, attr: str, value):
        super().__init__(mdb)
        self.i, self.attr, self.value = i, attr, value
        self.old_name = mdb.muscles[i].name
        self.label = (f"Set {MUSCLE_LABELS.get(attr, attr)} of {_m_name(mdb, i)} to "
                      f"{_fmt(value, MUSCLE_UNITS.get(attr, ''))}")

    def _do(self):
        self.db.set_muscle_field(self.i, self.attr, self.value)

    def _relabel(self):
        stored = getattr(self.db.muscles[self.i], self.attr)
        if self.attr == "name":
            self.label = f"Rename {self.old_name or f'row {self.i + 1}'} to {stored or '(no name)'}"
            return
        self.label = (f"Set {MUSCLE_LABELS.get(self.attr, self.attr)} of {_m_name(self.db, self.i)} to "
                      f"{_fmt(stored, MUSCLE_UNITS.get(self.attr, ''))}")


class SetAllocation(Command):
    """Set fraction P (and unit count N) of one fiber type of one muscle."""

    def __init__(self, mdb: MuscleDatabase, i: int, ft: str, fraction, n_units=None):
        super().__init__(mdb)
        self.i, self.ft, self.fraction, self.n_units = i, ft, fraction, n_units
        n = "" if n_units in (None, -1) else f"/{n_units}"
        self.label = f"Set {ft} of {_m_name(mdb, i)} to {_fmt(fraction)}{n}"

    def _do(self):
        return self.db.set_fraction_units(self.i, self.ft, self.fraction, self.n_units)


class SetUnit(Command):
    def __init__(self, mdb: MuscleDatabase, i: int, ft: str, k: int, value):
        super().__init__(mdb)
        self.i, self.ft, self.k, self.value = i, ft, k, value
        self.label = f"Set unit {k + 1} of {ft} in {_m_name(mdb, i)} to {_fmt(value)}"

    def _do(self):
        self.db.set_unit(self.i, self.ft, self.k, self.value)


class ApplyMethod(Command):
    """Apportion fiber types of muscles by default / geometric / equal."""

    def __init__(self, mdb: MuscleDatabase, muscles, fiber_types, method: str, g: float = 0.0):
        super().__init__(mdb)
        self.muscles, self.fiber_types, self.method, self.g = list(muscles), list(fiber_types), method, g
        how = f"geometric ({_fmt(g)})" if method == "geometric" else method
        who = _m_name(mdb, self.muscles[0]) if len(self.muscles) == 1 else f"{len(self.muscles)} muscles"
        self.label = f"Apportion {', '.join(self.fiber_types)} of {who} by {how}"

    def _do(self):
        self.db.apply_method(self.muscles, self.fiber_types, self.method, self.g)


class AddMuscle(Command):
    def __init__(self, mdb: MuscleDatabase, muscle: Muscle | None = None, index: int | None = None):
        super().__init__(mdb)
        self.muscle, self.index = muscle, index
        self.label = f"Add muscle {muscle.name}" if muscle is not None and muscle.name else "Add muscle"

    def _do(self):
        self.new_index = self.db.add_muscle(self.muscle, self.index)


class RemoveMuscles(Command):
    def __init__(self, mdb: MuscleDatabase, indices, verb: str = "Delete"):
        super().__init__(mdb)
        self.indices = sorted(set(indices))
        names = ", ".join(_m_name(mdb, i) for i in self.indices)
        self.label = f"{verb} muscle {names}" if len(self.indices) == 1 else f"{verb} muscles {names}"

    def _do(self):
        for i in reversed(self.indices):
            del self.db.muscles[i]


class MoveMuscle(Command):
    def __init__(self, mdb: MuscleDatabase, index: int, new_index: int):
        super().__init__(mdb)
        self.index, self.new_index = index, new_index
        self.label = f"Move muscle {_m_name(mdb, index)} to row {new_index + 1}"

    def _do(self):
        m = self.db.muscles.pop(self.index)
        self.db.muscles.insert(self.new_index, m)


class PasteMuscles(Command):
    """Insert copies of muscles (from any database; fiber types by name)."""

    def __init__(self, mdb: MuscleDatabase, muscles, index: int | None = None, verb: str = "Paste"):
        super().__init__(mdb)
        self.muscles = [m.copy() for m in muscles]
        self.index = index
        self.label = f"{verb} muscle{'s' if len(self.muscles) != 1 else ''} " + ", ".join(
            m.name or "(unnamed)" for m in self.muscles)

    def _do(self):
        at = self.index
        self.new_indices = []
        for m in self.muscles:
            i = self.db.paste_muscle(m, at)
            self.new_indices.append(i)
            at = None if at is None else at + 1


class ChangeFiberTypeDatabase(Command):
    def __init__(self, mdb: MuscleDatabase, new_db: FiberTypeDatabase, mapping: dict | None = None,
                 path: str = ""):
        super().__init__(mdb)
        self.new_db, self.mapping, self.path = new_db, dict(mapping or {}), path
        self.label = f"Select fiber-type database {path or new_db.path or ''}".strip()

    def _memo(self) -> dict:
        m = super()._memo()
        m[id(self.new_db)] = self.new_db
        return m

    def _do(self):
        self.db.change_fiber_type_db(self.new_db, self.mapping, self.path)


class SetRecruitment(Command):
    def __init__(self, mdb: MuscleDatabase, strategy: str):
        super().__init__(mdb)
        if strategy not in RECRUITMENT:
            raise ValueError(f"recruitment must be one of {list(RECRUITMENT)}")
        self.strategy = strategy
        self.label = f"Set recruitment strategy to {RECRUITMENT[strategy][0]}"

    def _do(self):
        self.db.recruitment = self.strategy


class SetOutputs(Command):
    def __init__(self, mdb: MuscleDatabase, outputs):
        super().__init__(mdb)
        bad = [o for o in outputs if o not in OUTPUTS]
        if bad:
            raise ValueError(f"unknown outputs {bad}; choose from {list(OUTPUTS)}")
        self.outputs = [o for o in OUTPUTS if o in outputs]
        self.label = "Set additional outputs: " + (", ".join(OUTPUTS[o] for o in self.outputs) or "none")

    def _do(self):
        self.db.outputs = list(self.outputs)


class RescaleFractions(Command):
    def __init__(self, mdb: MuscleDatabase, i: int):
        super().__init__(mdb)
        self.i = i
        self.label = f"Rescale fiber-type fractions of {_m_name(mdb, i)} to sum to 1"

    def _do(self):
        self.db.rescale_fractions(self.i)


class RescaleUnits(Command):
    def __init__(self, mdb: MuscleDatabase, i: int, ft: str):
        super().__init__(mdb)
        self.i, self.ft = i, ft
        self.label = f"Rescale units of {ft} in {_m_name(mdb, i)} to its fraction"

    def _do(self):
        self.db.rescale_units(self.i, self.ft)


class ApplySaveChoice(Command):
    """The user's answer to a save check (:meth:`MuscleDatabase.apply_save_choice`),
    undoable: a rescale is restored by undo."""

    def __init__(self, mdb: MuscleDatabase, issue, choice: str):
        super().__init__(mdb)
        self.issue, self.choice = issue, choice
        who = _m_name(mdb, issue.muscle) if issue.muscle is not None else "the database"
        what = f"units of {issue.fiber_type}" if issue.kind == "units" else "fiber-type fractions"
        self.label = f"Rescale {what} of {who}" if choice == "rescale" else f"{choice}: {issue.message}"
        #: False when the save must stop (the core's verdict)
        self.go_on = True

    def _do(self):
        self.go_on = self.db.apply_save_choice(self.issue, self.choice)


#: Every command class, for the property tests and the documentation.
FIBER_TYPE_COMMANDS = (SetFiberField, SetV05, SetF05, SetGeneralParameter, SetSarcomereLength,
                       SetDatabaseComment, AddFiberType, RemoveFiberType, MoveFiberType, PasteFiberType)
MUSCLE_COMMANDS = (SetMuscleField, SetAllocation, SetUnit, ApplyMethod, AddMuscle, RemoveMuscles,
                   MoveMuscle, PasteMuscles, ChangeFiberTypeDatabase, SetRecruitment, SetOutputs,
                   RescaleFractions, RescaleUnits, SetDatabaseComment)
