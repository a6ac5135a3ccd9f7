"""A document: one database, its command stack, and change notifications.

Free of Qt.  The apps' views subscribe to a :class:`Document` and are told
what changed after every edit, undo and redo, as napari's components emit
events: which muscle or fiber type (the object itself, which stays the same
object across undo and redo), which fields; what was added, removed or
moved; or that everything was replaced (a file opened).

The commands of :mod:`vm_core.commands` undo by restoring snapshots, which
builds new muscle and fiber-type objects.  The document puts the objects
the views know back in place (their contents updated), so that a view of
one muscle follows that muscle, never a row number.

>>> from vm_core import shipped, commands as C
>>> doc = Document(shipped.open_untitled(shipped.SAMPLE_MUSCLES))
>>> seen = []
>>> doc.subscribe(seen.extend)
>>> m = doc.db.muscles[1]
>>> _ = doc.execute(C.SetMuscleField(doc.db, 1, "mass", 20))
>>> [(c.kind, c.obj is m, c.fields) for c in seen]
[('changed', True, ('mass',))]
"""
from __future__ import annotations

from dataclasses import dataclass

from .commands import Command, CommandStack

#: kinds of :class:`Change`
CHANGED, ADDED, REMOVED, MOVED, DATABASE, RESET = "changed", "added", "removed", "moved", "database", "reset"


@dataclass(frozen=True)
class Change:
    """One change of a document.

    kind : "changed" (fields of *obj*), "added", "removed", "moved" (of *obj*,
        a muscle or fiber type), "database" (database-wide *fields*, e.g.
        recruitment, comments, general parameters, the fiber-type database),
        "reset" (a new database: show everything again).
    collection : "muscles", "fiber_types" or "" (database-wide / reset).
    index : the object's position after the change (before it, when removed).
    """

    kind: str
    obj: object = None
    collection: str = ""
    fields: tuple = ()
    index: int | None = None
    old_index: int | None = None


def _position(items, obj) -> int | None:
    for i, x in enumerate(items):
        if x is obj:
            return i
    return None


class Document:
    """Owns *db* (a fiber-type or muscle database) and its :class:`CommandStack`.

    :meth:`execute`, :meth:`undo` and :meth:`redo` apply commands and tell
    every subscriber, once per command, the list of :class:`Change` it made.
    A refused command raises (the database unchanged) and notifies nobody.
    """

    def __init__(self, db):
        self.db = db
        self.stack = CommandStack()
        self._listeners: list = []
        #: what caused the changes being notified: "execute", "undo", "redo" or "replace"
        self.cause = ""
        #: per command: (objects before, objects after) of every collection
        self._identity: dict[int, tuple[dict, dict]] = {}

    # -- listeners -------------------------------------------------------------
    def subscribe(self, callback) -> None:
        """*callback(changes)* runs after every change (a list of :class:`Change`)."""
        if callback not in self._listeners:
            self._listeners.append(callback)

    def unsubscribe(self, callback) -> None:
        if callback in self._listeners:
            self._listeners.remove(callback)

    def _emit(self, changes) -> None:
        if not changes:
            return
        for cb in list(self._listeners):
            cb(list(changes))

    # -- collections -------------------------------------------------------------
    def _holders(self):
        """(name, owner, attribute) of every list of objects views follow, and
        of the database-wide objects ('general')."""
        db = self.db
        if hasattr(db, "muscles"):
            ft = db.fiber_type_db
            return [("muscles", db, "muscles"), ("fiber_types", ft, "fiber_types")]
        return [("fiber_types", db, "fiber_types")]

    def _objects(self) -> dict:
        return {name: list(getattr(owner, attr)) for name, owner, attr in self._holders()}

    def _contents(self) -> dict:
        out = {}
        for name, owner, attr in self._holders():
            out[name] = [(x, x.to_dict()) for x in getattr(owner, attr)]
        out[""] = self._database_fields()
        return out

    def _database_fields(self) -> dict:
        db = self.db
        if hasattr(db, "muscles"):
            return {"recruitment": db.recruitment, "outputs": list(db.outputs), "comments": db.comments,
                    "fiber_type_path": db.fiber_type_path, "fiber_type_db": id(db.fiber_type_db),
                    **{f"general.{k}": v for k, v in db.fiber_type_db.general.to_dict().items()}}
        return {f"general.{k}": v for k, v in db.general.to_dict().items()}

    def _reattach(self, objects: dict) -> None:
        """Put the objects *objects* lists back in place, each taking the
        contents of the object now at its position (a snapshot's copy)."""
        for name, owner, attr in self._holders():
            want = objects.get(name)
            have = getattr(owner, attr)
            if want is None or len(want) != len(have):
                continue
            for i, (old, new) in enumerate(zip(want, have)):
                if old is not new:
                    old.__dict__.clear()
                    old.__dict__.update(new.__dict__)
                    have[i] = old

    @staticmethod
    def _diff(before: dict, after: dict) -> list[Change]:
        changes: list[Change] = []
        for name in after:
            if name == "":
                continue
            b, a = before.get(name, []), after[name]
            b_ids = {id(x): (i, d) for i, (x, d) in enumerate(b)}
            a_ids = {id(x) for x, _d in a}
            for i, (x, d) in enumerate(b):
                if id(x) not in a_ids:
                    changes.append(Change(REMOVED, x, name, index=i))
            kept_before = [x for x, _d in b if id(x) in a_ids]
            kept_after = [x for x, _d in a if id(x) in b_ids]
            moved = [x for x, y in zip(kept_before, kept_after) if x is not y]
            for i, (x, d) in enumerate(a):
                if id(x) not in b_ids:
                    changes.append(Change(ADDED, x, name, index=i))
                    continue
                j, old = b_ids[id(x)]
                if any(x is y for y in moved):
                    changes.append(Change(MOVED, x, name, index=i, old_index=j))
                fields = tuple(k for k in sorted(set(old) | set(d)) if old.get(k) != d.get(k))
                if fields:
                    changes.append(Change(CHANGED, x, name, fields=fields, index=i))
        bd, ad = before.get("", {}), after.get("", {})
        fields = tuple(k for k in ad if bd.get(k) != ad.get(k))
        if fields:
            changes.append(Change(DATABASE, fields=fields))
        return changes

    # -- commands ----------------------------------------------------------------
    def execute(self, command: Command) -> Command:
        """Apply *command* (raising, the database unchanged, when refused),
        push it and notify."""
        before_objs, before = self._objects(), self._contents()
        try:
            command.redo()
        except BaseException:
            self._reattach(before_objs)
            raise
        self._identity[id(command)] = (before_objs, self._objects())
        self.stack.push(command)
        self.cause = "execute"
        self._emit(self._diff(before, self._contents()))
        return command

    def _move(self, forward: bool) -> Command | None:
        done, undone = self.stack._done, self.stack._undone
        if not (undone if forward else done):
            return None
        command = (undone if forward else done)[-1]
        before = self._contents()
        (self.stack.redo if forward else self.stack.undo)()
        objs = self._identity.get(id(command))
        if objs is not None:
            self._reattach(objs[1] if forward else objs[0])
        self.cause = "redo" if forward else "undo"
        self._emit(self._diff(before, self._contents()))
        return command

    def undo(self) -> Command | None:
        """Undo the last command; returns it (None when there is none)."""
        return self._move(False)

    def redo(self) -> Command | None:
        return self._move(True)

    def can_undo(self) -> bool:
        return self.stack.can_undo()

    def can_redo(self) -> bool:
        return self.stack.can_redo()

    def replace(self, db) -> None:
        """Show another database (opened, new): an empty stack, views reset."""
        self.db = db
        self.stack = CommandStack()
        self._identity.clear()
        self.cause = "replace"
        self._emit([Change(RESET)])

    def notify_reset(self) -> None:
        """Tell the views to show everything again (e.g. after a save renamed the file)."""
        self.cause = "replace"
        self._emit([Change(RESET)])

    # -- lookups -----------------------------------------------------------------
    def index_of(self, obj) -> int | None:
        """Position of muscle or fiber type *obj* (by identity), None when gone."""
        for _name, owner, attr in self._holders():
            i = _position(getattr(owner, attr), obj)
            if i is not None:
                return i
        return None
