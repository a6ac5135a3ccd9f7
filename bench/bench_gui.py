"""GUI responsiveness figures (issues 4 and 5). Run: python bench/bench_gui.py

Offscreen.  Each figure is printed beside a baseline run in the same process:
- vm-fibertypes: redrawing every curve after an edit (3, 10 and 30 fiber
  types), against evaluating the same curves with vm_core.curves alone (the
  rest is the table, the undo snapshot and pyqtgraph's drawing);
- vm-muscles: a preview refresh after an edit of a 60-unit muscle (edit ->
  result drawn), against running the same protocol in the core directly.
Goal in both issues: well under 100 ms, typing never blocked.
"""
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
from benchutil import ROOT, best  # noqa: E402  (puts the repository on sys.path)

import numpy as np  # noqa: E402
from PySide6.QtWidgets import QApplication  # noqa: E402

import vm_core  # noqa: E402
from vm_core import curves, protocols, shipped  # noqa: E402


def database_with(n: int):
    """The feline database grown to *n* fiber types (copies, FL_omega varied)."""
    db = shipped.open_untitled(shipped.FELINE)
    k = 0
    while len(db.fiber_types) < n:
        ft = db.add_copy(k % 3)
        ft.FL_omega *= 1 + 0.01 * len(db.fiber_types)
        k += 1
    return db


def fibertypes(n: int):
    from vm_gui.fibertypes.window import FiberTypesWindow
    w = FiberTypesWindow(database_with(n))
    w.resize(1400, 900)
    w.show()
    QApplication.processEvents()
    db = w.db
    L = np.linspace(0.5, 1.8, 261)
    V = curves.velocity_range(db.fiber_types)
    f = curves.frequency_range(db.fiber_types)

    def evaluate():
        for ft in db.fiber_types:
            curves.force_length(ft, L)
            curves.force_velocity(ft, V)
            curves.activation_frequency_pps(ft, f)
        curves.passive_pe1(db.general, L)
        curves.passive_pe2(db.general, L)

    k = [0]

    def edit():   # an edit of one coefficient, then everything it repaints
        k[0] += 1
        w.edit_fiber_field(0, "FL_omega", 1.2 + 0.01 * (k[0] % 5))
        QApplication.processEvents()

    edit()
    base, full = best(evaluate, 7), best(edit, 7)
    print(f"vm-fibertypes redraw after an edit, {n:2d} fiber types: {full * 1e3:7.2f} ms   "
          f"(curve evaluation alone {base * 1e3:.2f} ms, ratio {full / base:.0f}x)")
    w.undo_stack.setClean()
    w.close()


def muscles():
    from vm_gui.muscles.window import MusclesWindow
    w = MusclesWindow(shipped.open_untitled(shipped.SAMPLE_MUSCLES))
    w.resize(1500, 950)
    w.show()
    row = w.mdb.index("Song App E")
    w.select_rows([row])
    w.wait_for_idle()
    model = vm_core.build_model(w.mdb, "Song App E")
    protocols.twitch(model)
    k = [0]

    from vm_core import commands as C

    def edit():  # an edit through the window's own command path, then the redrawn preview
        k[0] += 1
        w.run(C.SetMuscleField(w.mdb, row, "mass", 122.4 + 0.1 * (k[0] % 3)))
        w.wait_for_idle()

    def core_only():
        protocols.run(vm_core.build_model(w.mdb, "Song App E"), w.preview.protocol.currentData())

    edit()
    base, full = best(core_only, 7), best(edit, 7)
    print(f"vm-muscles preview refresh after an edit: {full * 1e3:7.2f} ms   "
          f"(core protocol alone {base * 1e3:.2f} ms, ratio {full / base:.1f}x; includes the debounce)")
    w.undo_stack.setClean()
    w.close()


def _main():
    app = QApplication.instance() or QApplication([])
    for n in (3, 10, 30):
        fibertypes(n)
    muscles()


if __name__ == "__main__":
    _main()
