"""Core commands on a QUndoStack that mirrors the document's command stack.

A core command is applied by :meth:`vm_core.document.Document.execute` first
(so that a refused value raises before anything is pushed); the wrapper's
first ``redo`` (called by ``QUndoStack.push``) is then a no-op, and every
later undo / redo goes through the document, which tells the views.
"""
from __future__ import annotations

from PySide6.QtGui import QUndoCommand

#: what the core raises for a refused edit (the database is left unchanged)
from vm_core.errors import VMError

REFUSALS = (VMError, ValueError, KeyError, IndexError, ArithmeticError)


class CoreCommand(QUndoCommand):
    """Wraps a :class:`vm_core.commands.Command` already executed by *document*."""

    def __init__(self, document, command):
        super().__init__(command.label)
        self.document = document
        self.command = command
        self._first = True

    def redo(self):
        if self._first:
            self._first = False
        else:
            self.document.redo()

    def undo(self):
        self.document.undo()
