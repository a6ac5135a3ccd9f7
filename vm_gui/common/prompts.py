"""One prompt service for every question an app asks.

Windows never call QMessageBox/QFileDialog directly: they call
``self.prompts.<method>``.  Tests install :class:`ScriptedPrompts`, which
answers from a script and records every question, so no test waits on a
modal dialog.
"""
from __future__ import annotations

from collections import deque

from PySide6.QtWidgets import QFileDialog, QInputDialog, QMessageBox, QWidget

DB_FILTER = "Virtual Muscle databases (*.json *.mat);;JSON (*.json);;MATLAB .mat (*.mat);;All files (*)"
SAVE_FILTER = "JSON (*.json);;MATLAB .mat (*.mat)"


def _with_extension(path: str, filters: str, selected: str = "") -> str:
    """Append the selected filter's extension unless *path* already ends with
    one of the extensions that *filters* name (e.g. ``*.json``, ``*.png``)."""
    import re
    exts = [e.lower() for e in re.findall(r"\*(\.[\w.]+)", filters or "")]
    if not exts:
        return path
    if path.lower().endswith(tuple(exts)):
        return path
    chosen = re.findall(r"\*(\.[\w.]+)", selected or "")
    return path + (chosen[0] if chosen else exts[0])


class PromptService:
    """Real dialogs.  Every method returns the user's answer (None = cancelled)."""

    def __init__(self, parent: QWidget | None = None):
        self.parent = parent

    def question(self, title: str, text: str, default: bool = True) -> bool:
        """Yes/No question; returns True for yes."""
        d = QMessageBox.Yes if default else QMessageBox.No
        r = QMessageBox.question(self.parent, title, text, QMessageBox.Yes | QMessageBox.No, d)
        return r == QMessageBox.Yes

    def choice(self, title: str, text: str, options: list[str], default: int = 0) -> str | None:
        """One of *options* (buttons), or None when the dialog is closed."""
        box = QMessageBox(self.parent)
        box.setWindowTitle(title)
        box.setText(text)
        buttons = [box.addButton(o, QMessageBox.ActionRole) for o in options]
        if buttons:
            box.setDefaultButton(buttons[default])
        box.exec()
        clicked = box.clickedButton()
        for o, b in zip(options, buttons):
            if b is clicked:
                return o
        return None

    def item(self, title: str, label: str, items: list[str], current: int = 0) -> str | None:
        """Pick one of *items* from a list; None when cancelled."""
        if not items:
            return None
        value, ok = QInputDialog.getItem(self.parent, title, label, items, current, False)
        return value if ok else None

    def text(self, title: str, label: str, default: str = "") -> str | None:
        value, ok = QInputDialog.getText(self.parent, title, label, text=default)
        return value if ok else None

    def multiline_text(self, title: str, label: str, default: str = "") -> str | None:
        """Several lines of text (comments); None when cancelled."""
        value, ok = QInputDialog.getMultiLineText(self.parent, title, label, default)
        return value if ok else None

    def open_file(self, title: str, filters: str = DB_FILTER, folder: str = "") -> str | None:
        path, _ = QFileDialog.getOpenFileName(self.parent, title, folder, filters)
        return path or None

    def save_file(self, title: str, filters: str = SAVE_FILTER, suggested: str = "") -> str | None:
        path, selected = QFileDialog.getSaveFileName(self.parent, title, suggested, filters)
        if not path:
            return None
        return _with_extension(path, filters, selected)

    def unsaved_changes(self, name: str) -> str | None:
        """'save', 'discard' or None (cancel)."""
        box = QMessageBox(self.parent)
        box.setWindowTitle("Unsaved changes")
        box.setText(f"{name} has unsaved changes. Save them?")
        box.setStandardButtons(QMessageBox.Save | QMessageBox.Discard | QMessageBox.Cancel)
        box.setDefaultButton(QMessageBox.Save)
        r = box.exec()
        return {QMessageBox.Save: "save", QMessageBox.Discard: "discard"}.get(r)

    def info(self, title: str, text: str) -> None:
        QMessageBox.information(self.parent, title, text)

    def warning(self, title: str, text: str) -> None:
        QMessageBox.warning(self.parent, title, text)

    def error(self, title: str, text: str) -> None:
        QMessageBox.critical(self.parent, title, text)


class UnansweredPrompt(AssertionError):
    """A scripted test met a question it had no answer for."""


class ScriptedPrompts(PromptService):
    """Answers questions from a script, for tests.

    ``answers`` is a list consumed in order; each entry answers the next
    question of any kind (bool for question, str for choice/item/text/file,
    None for cancel).  Informational messages (info, warning, error) consume
    nothing and are recorded in :attr:`messages`.  Every question is recorded
    in :attr:`asked` as (method, title, text).
    """

    def __init__(self, answers=None, parent=None):
        super().__init__(parent)
        self.answers = deque(answers or [])
        self.asked: list[tuple[str, str, str]] = []
        self.messages: list[tuple[str, str, str]] = []

    def add(self, *answers) -> None:
        self.answers.extend(answers)

    def _next(self, kind: str, title: str, text: str):
        self.asked.append((kind, title, text))
        if not self.answers:
            raise UnansweredPrompt(f"unanswered {kind}: {title}: {text}")
        return self.answers.popleft()

    def question(self, title, text, default=True):
        a = self._next("question", title, text)
        return default if a == "default" else bool(a)

    def choice(self, title, text, options, default=0):
        a = self._next("choice", title, text)
        if a is not None and a not in options:
            raise UnansweredPrompt(f"scripted answer {a!r} is not one of {options} for: {text}")
        return a

    def item(self, title, label, items, current=0):
        a = self._next("item", title, label)
        if a is not None and a not in items:
            raise UnansweredPrompt(f"scripted answer {a!r} is not one of {items} for: {label}")
        return a

    def text(self, title, label, default=""):
        return self._next("text", title, label)

    def multiline_text(self, title, label, default=""):
        return self._next("multiline_text", title, label)

    def open_file(self, title, filters=DB_FILTER, folder=""):
        a = self._next("open_file", title, "")
        return None if a is None else str(a)

    def save_file(self, title, filters=SAVE_FILTER, suggested=""):
        a = self._next("save_file", title, suggested)
        return None if a is None else str(a)

    def unsaved_changes(self, name):
        return self._next("unsaved_changes", "Unsaved changes", name)

    def info(self, title, text):
        self.messages.append(("info", title, text))

    def warning(self, title, text):
        self.messages.append(("warning", title, text))

    def error(self, title, text):
        self.messages.append(("error", title, text))


class BatchPrompts(PromptService):
    """Prompts for ``--screenshot``: nothing waits for a user.  Questions take
    their default (a choice or a file: cancelled), unsaved changes are
    discarded, messages go to stderr prefixed with *app*."""

    def __init__(self, app: str, parent=None):
        super().__init__(parent)
        self.app = app

    def _say(self, title, text):
        import sys
        print(f"{self.app}: {title}: {text}", file=sys.stderr)

    def question(self, title, text, default=True):
        self._say(title, text)
        return default

    def choice(self, title, text, options, default=0):
        self._say(title, text)
        return None

    def item(self, title, label, items, current=0):
        self._say(title, label)
        return None

    def text(self, title, label, default=""):
        return None

    def multiline_text(self, title, label, default=""):
        return None

    def open_file(self, *a, **k):
        return None

    def save_file(self, *a, **k):
        return None

    def unsaved_changes(self, name):
        return "discard"

    def info(self, title, text):
        self._say(title, text)

    def warning(self, title, text):
        self._say(title, text)

    def error(self, title, text):
        self._say(title, text)
