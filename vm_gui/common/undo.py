"""Core commands on a QUndoStack.

A core command is applied first (so that a refused value raises
ValidationError before anything is pushed); the wrapper's first ``redo``
(called by ``QUndoStack.push``) is then a no-op.
"""
from __future__ import annotations

from PySide6.QtGui import QUndoCommand, QUndoStack

from vm_core.errors import VMError


class CoreCommand(QUndoCommand):
    """Wraps a :class:`vm_core.commands.Command` that has already been applied."""

    def __init__(self, command, after=None):
        super().__init__(command.label)
        self.command = command
        self._after = after
        self._first = True

    def redo(self):
        if self._first:
            self._first = False
        else:
            self.command.redo()
        if self._after:
            self._after(self.command)

    def undo(self):
        self.command.undo()
        if self._after:
            self._after(self.command)


def push(stack: QUndoStack, command, after=None) -> str | None:
    """Apply *command* and push it on *stack*.

    Returns None on success, or the refusal message (the database is left
    unchanged) when the core refused the edit.  *after(command)* runs after
    every apply/undo/redo, e.g. to refresh views.
    """
    try:
        command.redo()
    except (VMError, ValueError, KeyError, IndexError, ArithmeticError) as e:
        # the core restores the database before re-raising, so any of these is a clean refusal
        return str(e).strip("'\"") if isinstance(e, KeyError) else str(e)
    stack.push(CoreCommand(command, after))
    return None
