"""vm-muscles preview: its settings (remembered), the sweep's axis, every
plot exported, and the notice of a slow computation (issue 11, items 4, 14
and 16)."""
from __future__ import annotations

import threading

import numpy as np
import pytest
from PySide6.QtGui import QImage

from vm_gui.common.recent import settings as app_settings
from vm_gui.muscles import preview_settings

from .muscles_helpers import make_window


@pytest.fixture(autouse=True)
def fresh_preview_settings():
    """Every test starts from, and leaves, the default preview settings."""
    def clear():
        s = app_settings(preview_settings.APP_NAME)
        s.remove(preview_settings.GROUP)
        s.sync()
    clear()
    yield
    clear()


def recording_compute(jobs):
    def compute(job):
        jobs.append(job)
        t = np.linspace(0, 0.5, 11)
        if job["protocol"] == "force-length":
            x = np.linspace(0.5, 1.7, 13)
            return {"curves": [{"muscle": n, "strategy": "s", "label": n, "x": x, "y": np.exp(-(x - 1) ** 2)}
                               for n in job["names"]],
                    "extra": [], "notes": [], "xlabel": ("Fascicle length", "L0"), "ylabel": ("Force", "F0")}
        return {"curves": [{"muscle": n, "strategy": "s", "label": n, "x": t, "y": 10 * t} for n in job["names"]],
                "extra": [{"muscle": n, "strategy": "s", "output": "activation", "label": f"{n}: activation",
                           "x": t, "y": t} for n in job["names"] for _o in job["outputs"]],
                "notes": []}
    return compute


def choose(combo, key):
    combo.setCurrentIndex(combo.findData(key))


# ---------------------------------------------------------------- item 4
def test_force_length_axis_reads_L0_after_a_time_plot(qtbot):
    w = make_window(qtbot, compute=recording_compute([]))
    w.select_rows([0])
    assert w.wait_for_idle()
    axis = w.preview.plot.getPlotItem().getAxis("bottom")
    w.preview.plot.getPlotItem().getViewBox().autoRange()       # as the next paint does
    assert axis.autoSIPrefixScale == 1000 and axis.labelUnitPrefix == "m"     # time in ms
    choose(w.preview.protocol, "force-length")
    assert w.wait_for_idle()
    w.preview.plot.getPlotItem().getViewBox().autoRange()
    assert axis.autoSIPrefixScale == 1.0
    assert axis.tickStrings([0.5, 1.0, 1.5], axis.autoSIPrefixScale * axis.scale, 0.5) == ["0.5", "1.0", "1.5"]
    assert "Fascicle length (L0)" in axis.labelString()
    choose(w.preview.protocol, "twitch")
    assert w.wait_for_idle()
    w.preview.plot.getPlotItem().getViewBox().autoRange()
    assert axis.autoSIPrefixScale == 1000                                      # the time plot keeps ms


# ---------------------------------------------------------------- item 14
def test_settings_reach_the_computation_and_are_remembered(qtbot):
    jobs = []
    w = make_window(qtbot, compute=recording_compute(jobs))
    w.select_rows([0])
    bar = w.preview.settings_bar
    choose(w.preview.protocol, "tetanus")
    bar.activation.setValue(0.4)
    choose(bar.length_unit, "Lpath")
    bar.length.setValue(0.95)
    bar.duration.setValue(1.5)
    assert w.wait_for_idle()
    s = jobs[-1]["settings"]
    assert (s.activation, s.length, s.length_unit, s.duration, s.frequency) == (0.4, 0.95, "Lpath", 1.5, None)
    # the FES rate is greyed out unless a strategy is FES; the sweep takes no length nor duration
    assert not bar.frequency.isEnabled()
    choose(w.preview.strategy, "intramuscular-fes")
    assert bar.frequency.isEnabled()
    bar.frequency.setValue(25)
    choose(w.preview.protocol, "force-length")
    assert not bar.length.isEnabled() and not bar.duration.isEnabled() and bar.activation.isEnabled()
    assert w.wait_for_idle()
    assert jobs[-1]["settings"].frequency == 25
    # the manual's input advice: off by default, greyed where it changes nothing
    assert (jobs[-1]["settings"].smooth_length, jobs[-1]["settings"].activation_exponent) == (None, None)
    assert not bar.smooth_length.isEnabled() and bar.activation_exponent.isEnabled()
    choose(w.preview.protocol, "stretch")
    assert bar.smooth_length.isEnabled()
    assert bar.smooth_length.specialValueText() == "off"
    bar.smooth_length.stepUp()                       # from "off" to the first valid cut-off
    bar.smooth_length.setValue(8)
    bar.activation_exponent.setValue(0.5)
    assert w.wait_for_idle()
    assert (jobs[-1]["settings"].smooth_length, jobs[-1]["settings"].activation_exponent) == (8, 0.5)
    choose(w.preview.protocol, "twitch")
    assert not bar.smooth_length.isEnabled() and not bar.activation_exponent.isEnabled()
    # centimetres keep their own value
    choose(bar.length_unit, "cm")
    bar.length.setValue(31.5)
    w2 = make_window(qtbot, compute=recording_compute([]))
    b2 = w2.preview.settings_bar
    v = b2.value()
    assert (v.activation, v.length_unit, v.length, v.frequency, v.duration) == (0.4, "cm", 31.5, 25, 1.5)
    assert (v.smooth_length, v.activation_exponent) == (8, 0.5)
    choose(b2.length_unit, "Lpath")
    assert b2.length.value() == 0.95


def test_real_preview_follows_the_settings(qtbot):
    w = make_window(qtbot)
    row = w.mdb.index("Brachialis")
    w.select_rows([row])
    choose(w.preview.protocol, "tetanus")
    w.preview.settings_bar.set_value(activation=0.5, length_unit="Lpath", length=0.9, duration=0.6)
    assert w.wait_for_idle()
    r = w.preview.last_result
    assert "error" not in r, r.get("error")
    (c,) = r["curves"]
    assert c["x"][-1] == pytest.approx(0.6)
    full = c["y"].max()
    w.preview.settings_bar.set_value(activation=1.0)
    assert w.wait_for_idle()
    assert w.preview.last_result["curves"][0]["y"].max() > 1.2 * full
    # a value the core refuses is shown, naming the setting, and nothing crashes
    w.preview.settings_bar.set_value(duration=0.01)
    assert w.wait_for_idle()
    assert "duration" in w.preview.last_result.get("error", "")


def test_export_holds_every_plot_with_units(qtbot, tmp_path):
    w = make_window(qtbot, compute=recording_compute([]))
    w.select_rows([0])
    w.output_actions["activation"].trigger()
    assert w.wait_for_idle()
    assert w.preview.extra.isVisible()
    png = w.preview.export(str(tmp_path / "p.png"))
    img = QImage(png)
    split = w.preview.split
    assert (img.width(), img.height()) == (split.width(), split.height())
    assert img.height() > w.preview.plot.height() + w.preview.extra.height() - 10   # both plots
    svg = (tmp_path / "p.svg")
    w.preview.export(str(svg))
    text = svg.read_text()
    assert "Outputs" in text and "Force" in text and "Export plots" not in text
    w.preview.export(str(tmp_path / "p.csv"))
    head = (tmp_path / "p.csv").read_text().splitlines()[0].split(",")
    name = w.mdb.muscles[0].name
    assert head == [f"{name}: time (s)", f"{name}: force (N)", f"{name}: activation \u2014 time (s)",
                    f"{name}: activation"]


# ---------------------------------------------------------------- item 16
def test_a_slow_first_preview_says_what_it_waits_for(qtbot):
    release = threading.Event()
    fast = recording_compute([])

    def slow(job):
        release.wait(30)
        return fast(job)

    w = make_window(qtbot, compute=slow)
    w.preview.slow_notice_ms = 0            # the notice's delay (1 s in use) is not what is tested
    w.select_rows([0])
    w.preview.request(immediate=True)
    qtbot.waitUntil(lambda: w.preview.waiting.isVisible(), timeout=10000)
    assert "Computing preview" in w.preview.status.text()
    assert "simulator" in w.preview.waiting_text
    assert w.statusBar().currentMessage().startswith("Computing preview")
    release.set()
    assert w.wait_for_idle()
    assert not w.preview.waiting.isVisible()
    assert w.preview.status.text().startswith("computed in")
    assert not w.statusBar().currentMessage().startswith("Computing preview")


def test_a_fast_preview_shows_no_notice(qtbot):
    w = make_window(qtbot, compute=recording_compute([]))
    w.select_rows([0])
    w.preview.request(immediate=True)
    assert w.wait_for_idle()
    assert not w.preview.waiting.isVisible() and not w.preview._notice_timer.isActive()


def test_the_settings_fit_a_1024_pixel_window(qtbot):
    w = make_window(qtbot, compute=recording_compute([]))
    assert w.preview.minimumSizeHint().width() <= 1000
    assert w.minimumSizeHint().width() <= 1024
