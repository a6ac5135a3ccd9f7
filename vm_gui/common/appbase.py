"""Start-up shared by both apps: arguments, QApplication, --screenshot."""
from __future__ import annotations

import argparse
import os
import sys


def parse_args(prog: str, description: str, argv=None, fiber_types: bool = False):
    """The apps' arguments: FILE, --screenshot PNG, and (vm-muscles)
    --fiber-types FILE, which the core's missing-file message suggests."""
    p = argparse.ArgumentParser(prog=prog, description=description)
    p.add_argument("file", nargs="?", help="database to open (.json or original .mat)")
    if fiber_types:
        p.add_argument("--fiber-types", metavar="FILE",
                       help="fiber-type database for FILE (overrides the one it names); without FILE, a new "
                            "muscle database on it")
    p.add_argument("--screenshot", metavar="PNG",
                   help="render the main window offscreen, save it as PNG and exit")
    return p.parse_args(argv)


def make_app(screenshot: bool):
    if screenshot:
        os.environ["QT_QPA_PLATFORM"] = "offscreen"
    from PySide6.QtWidgets import QApplication
    app = QApplication.instance() or QApplication(sys.argv[:1])
    app.setOrganizationName("VirtualMuscle")
    return app


def save_screenshot(window, path: str, width: int = 1400, height: int = 900) -> int:
    """Show *window* at width x height, let it draw, save a PNG; returns 0."""
    from PySide6.QtCore import QCoreApplication, QEventLoop
    window.resize(width, height)
    window.show()
    for _ in range(10):
        QCoreApplication.processEvents(QEventLoop.AllEvents, 50)
    if hasattr(window, "wait_for_idle"):
        window.wait_for_idle()
        for _ in range(5):
            QCoreApplication.processEvents(QEventLoop.AllEvents, 50)
    ok = window.grab().save(path, "PNG")
    if not ok:
        print(f"could not write {path}", file=sys.stderr)
        return 1
    return 0
