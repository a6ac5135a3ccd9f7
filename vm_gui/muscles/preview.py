"""Preview of force responses, computed off the UI thread.

Each edit or selection change schedules a job (debounced); the job works on
a snapshot of the selected muscles and runs in a QThreadPool.  Every job
carries a generation number: a result is drawn only when it belongs to the
newest job, so a slow, stale result never overwrites a newer one.
"""
from __future__ import annotations

import time
import traceback

import pyqtgraph as pg
from PySide6.QtCore import QCoreApplication, QEventLoop, QObject, QRunnable, QThreadPool, QTimer, Signal
from PySide6.QtWidgets import (QCheckBox, QComboBox, QHBoxLayout, QLabel, QPushButton, QSplitter,
                               QVBoxLayout, QWidget)
from PySide6.QtCore import Qt

from vm_core.muscles import MuscleDatabase, RECRUITMENT
from vm_gui.common.plotexport import EXPORT_FILTER, export_csv, export_widget_png, export_widget_svg

from . import preview_compute
from .preview_settings import PreviewSettingsBar

PALETTE = [(31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189), (255, 127, 14),
           (23, 190, 207), (140, 86, 75), (227, 119, 194)]
DASHES = [Qt.SolidLine, Qt.DashLine, Qt.DotLine, Qt.DashDotLine]
MAX_MUSCLES = 6
DEBOUNCE_MS = 10
#: a computation taking longer than this says what it waits for
SLOW_NOTICE_MS = 1000


SI_UNITS = ("N", "s", "m")


def _label(plot, side, name, unit=""):
    """Axis label; SI prefixes (mN, ms) only for SI units, never for F0 or L0."""
    axis = plot.getPlotItem().getAxis(side)
    if unit in SI_UNITS:
        plot.setLabel(side, name, units=unit)
        axis.enableAutoSIPrefix(True)
    else:
        # no prefix ranges at all: the scale of a previous SI axis (x1000 for
        # ms) is dropped too (enableAutoSIPrefix(False) alone keeps it)
        plot.setLabel(side, f"{name} ({unit})" if unit else name, units=None, siPrefixEnableRanges=())
        axis.enableAutoSIPrefix(False)


class _Signals(QObject):
    done = Signal(int, object)


class _Job(QRunnable):
    def __init__(self, gen, job, fn, signals, newest, describe=str):
        super().__init__()
        self.gen, self.job, self.fn, self.signals, self.newest = gen, job, fn, signals, newest
        self.describe = describe   # an error's text, naming fields as the window does
        self.setAutoDelete(True)

    def run(self):
        t0 = time.perf_counter()
        if self.newest() != self.gen:   # superseded before it started: skip the work
            self.signals.done.emit(self.gen, {"skipped": True})
            return
        try:
            res = self.fn(self.job)
        except Exception as e:  # reported in the panel, never raised into Qt
            res = {"error": f"{type(e).__name__}: {self.describe(e)}", "trace": traceback.format_exc()}
        res["seconds"] = time.perf_counter() - t0
        self.signals.done.emit(self.gen, res)


class PreviewPanel(QWidget):
    """Force-response preview of the selected muscles.

    Attributes
    ----------
    compute_fn : callable
        ``compute_fn(job) -> result``; replaceable in tests.
    generation : int
        Number of the newest job; ``drawn_generation`` is the one shown.
    """

    def __init__(self, window):
        super().__init__(window)
        self.window = window
        self.compute_fn = preview_compute.compute
        self.generation = 0
        self.drawn_generation = 0
        self.dropped = 0
        self.last_result = None
        self.pool = QThreadPool(self)
        self.pool.setMaxThreadCount(2)
        self.signals = _Signals(self)
        self.signals.done.connect(self._on_done)
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(DEBOUNCE_MS)
        self._timer.timeout.connect(self._start_job)
        self._closed = False
        self.slow_notice_ms = SLOW_NOTICE_MS
        self._notice_timer = QTimer(self)
        self._notice_timer.setSingleShot(True)
        self._notice_timer.timeout.connect(self._show_waiting)
        self._started_at = 0.0
        self.waiting_text = ""

        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        bar = QHBoxLayout()
        bar.addWidget(QLabel("Preview:"))
        self.protocol = QComboBox()
        for key, label, tip in preview_compute.PROTOCOLS:
            self.protocol.addItem(label, key)
            self.protocol.setItemData(self.protocol.count() - 1, tip, Qt.ToolTipRole)
        self.protocol.setToolTip("Test response to compute for the selected muscles")
        self.protocol.currentIndexChanged.connect(lambda _i: self.request())
        bar.addWidget(self.protocol)
        bar.addWidget(QLabel("Strategy:"))
        self.strategy = QComboBox()
        self.strategy.addItem("Database strategy", "db")
        for key, (label, _o) in RECRUITMENT.items():
            self.strategy.addItem(label, key)
        self.strategy.addItem("All four (overlay)", "all")
        self.strategy.setToolTip("Recruitment strategy of the preview; 'All four' overlays them")
        self.strategy.currentIndexChanged.connect(lambda _i: self.request())
        bar.addWidget(self.strategy)
        self.show_outputs = QCheckBox("Additional outputs")
        self.show_outputs.setChecked(True)
        self.show_outputs.setToolTip("Plot the chosen additional outputs (Model → Additional Outputs) below")
        self.show_outputs.toggled.connect(lambda _c: self.request())
        bar.addWidget(self.show_outputs)
        bar.addStretch(1)
        self.status = QLabel("")
        self.status.setMinimumWidth(130)
        bar.addWidget(self.status)
        self.export_button = QPushButton("Export plots…")
        self.export_button.setToolTip("Save the preview's plots (force and additional outputs) as a PNG or "
                                      "SVG picture, or their data as CSV")
        self.export_button.clicked.connect(window.committing(self.export))
        bar.addWidget(self.export_button)
        lay.addLayout(bar)
        self.settings_bar = PreviewSettingsBar(self)
        self.settings_bar.changed.connect(self.request)
        self.protocol.currentIndexChanged.connect(lambda _i: self._update_applicable())
        self.strategy.currentIndexChanged.connect(lambda _i: self._update_applicable())
        lay.addWidget(self.settings_bar)

        pg.setConfigOptions(antialias=True, background="w", foreground="k")
        self.plot = pg.PlotWidget()
        self.plot.setLabel("left", "Force", units="N")
        self.plot.setLabel("bottom", "Time", units="s")
        self.plot.showGrid(x=True, y=True, alpha=0.25)
        self.legend = self.plot.addLegend(offset=(10, 5))
        self.extra = pg.PlotWidget()
        self.extra.setLabel("left", "Outputs")
        self.extra.setLabel("bottom", "Time", units="s")
        self.extra.showGrid(x=True, y=True, alpha=0.25)
        self.extra_legend = self.extra.addLegend(offset=(10, 2), colCount=4)
        self.extra.setXLink(self.plot)
        self.split = QSplitter(Qt.Vertical)
        self.split.addWidget(self.plot)
        self.split.addWidget(self.extra)
        self.split.setSizes([300, 120])
        self.extra.hide()
        lay.addWidget(self.split, 1)
        self.waiting = pg.TextItem("", color=(60, 60, 60), anchor=(0.5, 0.5))
        self.waiting.setZValue(100)
        self.waiting.hide()
        self._update_applicable()

    # ------------------------------------------------------------ jobs
    def strategies(self) -> list[str]:
        k = self.strategy.currentData()
        if k == "db":
            return [self.window.mdb.recruitment]
        if k == "all":
            return list(RECRUITMENT)
        return [k]

    def make_job(self) -> dict | None:
        """A snapshot of what to compute (the core objects are copied)."""
        mdb = self.window.mdb
        named = [r for r in self.window.selected_rows() if mdb.muscles[r].name]
        rows = named[:MAX_MUSCLES]
        if not rows:
            return None
        notes = [f"showing the first {MAX_MUSCLES} of {len(named)} selected muscles"] if len(named) > len(rows) \
            else []
        snap = MuscleDatabase(mdb.fiber_type_db.copy(), [mdb.muscles[r].copy() for r in rows],
                              fiber_type_path=mdb.fiber_type_path)
        snap.recruitment = mdb.recruitment
        snap.outputs = list(mdb.outputs)
        outputs = list(mdb.outputs) if self.show_outputs.isChecked() else []
        return {"db": snap, "names": [m.name for m in snap.muscles], "strategies": self.strategies(),
                "protocol": self.protocol.currentData(), "outputs": outputs, "notes": notes,
                "settings": self.settings_bar.value()}

    def _update_applicable(self):
        self.settings_bar.applicable(self.protocol.currentData(), "intramuscular-fes" in self.strategies())

    def request(self, immediate: bool = False):
        """Schedule a recomputation (debounced)."""
        if self._closed:
            return
        if immediate:
            self._timer.stop()
            self._start_job()
        else:
            self._timer.start()

    def _start_job(self):
        if self._closed:
            return
        self._update_applicable()
        job = self.make_job()
        self.generation += 1
        gen = self.generation
        if job is None:
            self._draw(gen, {"curves": [], "extra": [], "notes": ["select a named muscle to preview it"]})
            return
        self.status.setText("computing…")
        self._started_at = time.monotonic()
        self._notice_timer.start(self.slow_notice_ms)
        self.pool.clear()               # queued jobs not yet started are stale now
        self.pool.start(_Job(gen, job, self.compute_fn, self.signals, lambda: self.generation,
                             self.window.field_labels.message))

    def _on_done(self, gen: int, result):
        if self._closed:
            return
        if gen != self.generation or gen < self.drawn_generation:
            self.dropped += 1  # stale: a newer job is pending or drawn
            return
        self._draw(gen, result)

    def _show_waiting(self):
        """The computation takes long: say what it waits for (status and plot)."""
        if self._closed or not self.busy():
            return
        first = self.drawn_generation == 0 or self.last_result is None or "curves" not in self.last_result
        self.waiting_text = ("Computing preview… (the first preview after an install also waits for the "
                             "simulator to be ready)" if first else "Computing preview…")
        self.status.setText(self.waiting_text)
        self.window.statusBar().showMessage(self.waiting_text, 0)
        self.waiting.setText(self.waiting_text)
        if self.waiting.scene() is None:
            self.plot.addItem(self.waiting, ignoreBounds=True)
        vb = self.plot.getPlotItem().getViewBox()
        (x0, x1), (y0, y1) = vb.viewRange()
        self.waiting.setPos((x0 + x1) / 2, (y0 + y1) / 2)
        self.waiting.show()

    def _hide_waiting(self):
        self._notice_timer.stop()
        if self.waiting_text:
            self.waiting_text = ""
            if self.window.statusBar().currentMessage().startswith("Computing preview"):
                self.window.statusBar().clearMessage()
        self.waiting.hide()

    def busy(self) -> bool:
        return self._timer.isActive() or self.drawn_generation < self.generation

    def wait_for_idle(self, timeout: float = 60.0) -> bool:
        """Process events until the newest job is drawn; False on timeout."""
        end = time.monotonic() + timeout
        while self.busy():
            if time.monotonic() > end:
                return False
            self.pool.waitForDone(2)
            QCoreApplication.processEvents(QEventLoop.AllEvents, 5)
        return True

    def shutdown(self):
        self._closed = True
        self._timer.stop()
        self._notice_timer.stop()
        self.pool.clear()
        self.pool.waitForDone(30000)

    # ------------------------------------------------------------- draw
    def _draw(self, gen: int, result: dict):
        self.drawn_generation = gen
        self.last_result = result
        self._hide_waiting()
        if self.waiting.scene() is not None:
            self.plot.removeItem(self.waiting)
        self.plot.clear()
        self.extra.clear()
        if self.legend is not None:
            self.legend.clear()
        self.extra_legend.clear()
        if "error" in result:
            self.status.setText("preview failed")
            self.status.setToolTip(result["error"])
            self.window.statusBar().showMessage("Preview: " + result["error"], 10000)
            t = pg.TextItem(result["error"], color=(180, 0, 0), anchor=(0, 0))
            self.plot.addItem(t)
            t.setPos(0, 0)
            return
        xl = result.get("xlabel", ("Time", "s"))
        _label(self.plot, "bottom", *xl)
        _label(self.extra, "bottom", *xl)
        _label(self.plot, "left", *result.get("ylabel", ("Force", "N")))
        _label(self.extra, "left", "Outputs" if xl[1] == "s" else "Passive", "" if xl[1] == "s" else "F0")
        muscles = list(dict.fromkeys(c["muscle"] for c in result["curves"]))
        strategies = list(dict.fromkeys(c["strategy"] for c in result["curves"]))

        def colour(c):
            # one muscle: a colour per strategy; several: a colour per muscle, a dash per strategy
            k = strategies.index(c["strategy"]) if len(muscles) == 1 else muscles.index(c["muscle"])
            return PALETTE[k % len(PALETTE)]

        def dash(c):
            return Qt.SolidLine if len(muscles) == 1 else DASHES[strategies.index(c["strategy"]) % len(DASHES)]

        for c in result["curves"]:
            self.plot.plot(c["x"], c["y"], pen=pg.mkPen(color=colour(c), width=2, style=dash(c)), name=c["label"])
        kinds = list(dict.fromkeys(c.get("output", c["label"]) for c in result.get("extra", [])))
        for c in result.get("extra", []):
            kind = c.get("output", c["label"])
            style = DASHES[kinds.index(kind) % len(DASHES)]
            first = c is next(x for x in result["extra"] if x.get("output", x["label"]) == kind)
            self.extra.plot(c["x"], c["y"], pen=pg.mkPen(color=colour(c), width=1.5, style=style),
                            name=kind if first else None)
        self.extra.setVisible(bool(result.get("extra")))
        sizes = self.split.sizes()
        if self.extra.isVisible() and len(sizes) == 2 and sizes[1] < 40 < sum(sizes):
            total = sum(sizes)     # hidden when the splitter was laid out: give it its share back
            self.split.setSizes([total - total * 2 // 7, total * 2 // 7])
        notes = result.get("notes", [])
        secs = result.get("seconds")
        txt = f"computed in {secs * 1000:.0f} ms" if secs is not None else ""
        self.status.setText("; ".join([*notes[:1], txt]).strip("; "))
        self.status.setToolTip("\n".join(notes))

    def csv_columns(self):
        """(curves [(name, x, y)], header) of every drawn preview curve, the
        column titles with their units."""
        r = self.last_result or {}
        if "curves" not in r:
            return [], []
        xname, xunit = r.get("xlabel", ("Time", "s"))
        yname, yunit = r.get("ylabel", ("Force", "N"))
        curves, header = [], []
        for c in r["curves"]:
            curves.append((c["label"], c["x"], c["y"]))
            header += [f"{c['label']}: {xname.lower()} ({xunit})", f"{c['label']}: {yname.lower()} ({yunit})"]
        for c in r.get("extra", []):
            curves.append((c["label"], c["x"], c["y"]))
            header += [f"{c['label']} \u2014 {xname.lower()} ({xunit})", c["label"]]
        return curves, header

    def export(self, path=None):
        """Export every plot of the preview (force and additional outputs):
        .png or .svg (the plots only), .csv (their data, headers with units)."""
        p = path or self.window.prompts.save_file("Export preview plots", EXPORT_FILTER, "preview.png")
        if not p:
            return None
        if not p.lower().endswith((".png", ".svg", ".csv")):
            p += ".png"
        try:
            if p.lower().endswith(".csv"):
                curves, header = self.csv_columns()
                if not curves:
                    raise ValueError("the preview shows no curve to export")
                export_csv(curves, p, header=header)
            elif p.lower().endswith(".svg"):
                export_widget_svg(self.split, p, title="Virtual Muscle preview")
            else:
                export_widget_png(self.split, p)
        except (OSError, ValueError) as e:
            self.window.prompts.error("Cannot export the plots", str(e))
            return None
        self.window.statusBar().showMessage(f"Plots written to {p}", 8000)
        return p
