"""vm-muscles: preview threading (stale results), menu walk, --screenshot."""
from __future__ import annotations

import os
import subprocess
import sys
import threading

import numpy as np

from vm_gui.common.prompts import ScriptedPrompts

from .muscles_helpers import column, edit_cell, make_window


def mass_compute(job):
    t = np.linspace(0, 1, 20)
    curves = [{"muscle": m.name, "strategy": s, "label": m.name, "x": t, "y": m.mass * t}
              for m in job["db"].muscles for s in job["strategies"]]
    extra = [{"muscle": m.name, "strategy": "x", "label": f"{m.name}: {o}", "x": t, "y": t}
             for m in job["db"].muscles for o in job["outputs"]]
    return {"curves": curves, "extra": extra, "notes": []}


def test_preview_updates_after_edit(qtbot):
    w = make_window(qtbot, compute=mass_compute)
    w.select_rows([0])
    assert w.wait_for_idle()
    g = w.preview.drawn_generation
    assert w.preview.last_result["curves"][0]["y"][-1] == 140
    edit_cell(qtbot, w.table, 0, column(w, "mass"), "160")
    assert w.wait_for_idle()
    assert w.preview.drawn_generation > g
    assert w.preview.last_result["curves"][0]["y"][-1] == 160
    items = w.preview.plot.getPlotItem().listDataItems()
    assert len(items) == 1 and items[0].getData()[1][-1] == 160


def test_slow_stale_result_never_overwrites_newer(qtbot):
    release = threading.Event()
    started = threading.Event()

    def slow_then_fast(job):
        if job["db"].muscles[0].mass == 140:      # the first, stale job
            started.set()
            release.wait(30)
        return mass_compute(job)

    w = make_window(qtbot, compute=slow_then_fast)
    w.select_rows([0])
    w.preview.request(immediate=True)
    assert started.wait(30)
    edit_cell(qtbot, w.table, 0, column(w, "mass"), "170")
    assert w.wait_for_idle()
    assert w.preview.last_result["curves"][0]["y"][-1] == 170
    drawn = w.preview.drawn_generation
    release.set()
    w.preview.pool.waitForDone(30000)
    qtbot.waitUntil(lambda: w.preview.dropped >= 1, timeout=30000)
    assert w.preview.drawn_generation == drawn
    assert w.preview.last_result["curves"][0]["y"][-1] == 170


def test_preview_overlay_muscles_strategies_and_outputs(qtbot, tmp_path):
    w = make_window(qtbot, compute=mass_compute)
    w.select_rows([0, 1])
    w.output_actions["activation"].trigger()
    w.preview.strategy.setCurrentIndex(w.preview.strategy.findData("all"))
    assert w.wait_for_idle()
    assert len(w.preview.plot.getPlotItem().listDataItems()) == 8
    assert w.preview.extra.isVisible() and len(w.preview.extra.getPlotItem().listDataItems()) == 2
    for ext in ("png", "svg", "csv"):
        w.prompts.add(str(tmp_path / f"p.{ext}"))
        w.preview.export()
        assert (tmp_path / f"p.{ext}").stat().st_size > 100
    head = (tmp_path / "p.csv").read_text().splitlines()[0]
    assert head.startswith("Brachialis: time (s),Brachialis: force (N)")
    assert "Brachialis: activation \u2014 time (s),Brachialis: activation," in head


def test_preview_limits_overlay_to_six_muscles(qtbot):
    w = make_window(qtbot, compute=mass_compute)
    w.select_rows(range(7))
    assert w.wait_for_idle()
    assert len(w.preview.plot.getPlotItem().listDataItems()) == 6


def test_preview_error_is_shown_not_raised(qtbot):
    def boom(job):
        raise ValueError("no model for you")
    w = make_window(qtbot, compute=boom)
    w.select_rows([0])
    assert w.wait_for_idle()
    assert "no model for you" in w.statusBar().currentMessage()


class CancelEverything(ScriptedPrompts):
    """Answers every question with cancel (None); discards unsaved changes."""

    def _next(self, kind, title, text):
        self.asked.append((kind, title, text))
        return None

    def unsaved_changes(self, name):
        self.asked.append(("unsaved_changes", "", name))
        return "discard"


def _actions(menu):
    for a in menu.actions():
        if a.menu() is not None:
            yield from _actions(a.menu())
        elif not a.isSeparator():
            yield a


def test_menu_walk_triggers_every_action(qtbot):
    w = make_window(qtbot, compute=mass_compute)
    w.prompts = CancelEverything()
    w.select_rows([0])
    w.act_copy.trigger()           # so that Paste is enabled
    quit_action = None
    count = 0
    opened = set()
    for top in w.menuBar().actions():
        for a in _actions(top.menu()):
            if a is w.act_quit:
                quit_action = a
                continue
            if not a.isEnabled():
                continue
            w.select_rows([0])
            a.trigger()
            count += 1
            for d in list(w.secondary_windows):
                opened.add(type(d).__name__)
                d.close()
    assert count >= 30
    assert opened == {"ManualDistributionDialog", "FiberTypeParamsDialog"}
    assert len(w.help_windows) == 5
    quit_action.trigger()
    assert not w.isVisible()


def test_screenshot_option(tmp_path, reference_dir):
    png = tmp_path / "shot.png"
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    r = subprocess.run([sys.executable, "-m", "vm_gui.muscles.app",
                        str(reference_dir / "sample_muscles_original_layout.mat"), "--screenshot", str(png)],
                       capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == 0, r.stderr
    from PySide6.QtGui import QImage
    img = QImage(str(png))
    assert img.width() >= 1200 and img.height() >= 800
