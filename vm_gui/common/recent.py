"""Recent files, kept in QSettings (INI format)."""
from __future__ import annotations

import os

from PySide6.QtCore import QSettings

MAX_RECENT = 8


def settings(app_name: str) -> QSettings:
    return QSettings(QSettings.IniFormat, QSettings.UserScope, "VirtualMuscle", app_name)


class RecentFiles:
    def __init__(self, app_name: str):
        self.app_name = app_name

    def paths(self) -> list[str]:
        v = settings(self.app_name).value("recent", [])
        if isinstance(v, str):
            v = [v]
        return [p for p in (v or []) if p]

    def add(self, path: str) -> None:
        path = os.path.abspath(path)
        items = [path] + [p for p in self.paths() if p != path]
        s = settings(self.app_name)
        s.setValue("recent", items[:MAX_RECENT])
        s.sync()

    def remove(self, path: str) -> None:
        s = settings(self.app_name)
        s.setValue("recent", [p for p in self.paths() if p != path])
        s.sync()

    def clear(self) -> None:
        s = settings(self.app_name)
        s.setValue("recent", [])
        s.sync()
