"""Live curves of the fiber types (pyqtgraph): FL, FV, Af, passive, tendon.

The numbers come from :mod:`vm_core.curves`; this panel only draws them.

Which fiber types are drawn is explicit: all of them, the table's selected
columns, or the ones checked in the panel's list (:data:`DRAW_MODES`).
Each fiber type keeps one style, by column: one of ten colours and, from
the eleventh type on, a dash pattern and a mark symbol of its own, so that
up to 40 types stay distinct.  The plot items are created once and reused
(a redraw only hands new data to the curves that changed): recreating them
was what made a redraw slow.
"""
from __future__ import annotations

import os
import time

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QSize, Qt, Signal
from PySide6.QtGui import QColor, QIcon, QPainter, QPen, QPixmap
from PySide6.QtWidgets import (QComboBox, QDoubleSpinBox, QGridLayout, QHBoxLayout, QLabel,
                               QListWidget, QListWidgetItem, QPushButton, QVBoxLayout, QWidget)

from vm_core import curves
from vm_gui.common.plotexport import export_csv, export_widget_png, export_widget_svg
from vm_gui.common.recent import settings as app_settings

PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
           "#17becf", "#7f7f7f", "#bcbd22"]
DASHES = [Qt.SolidLine, Qt.DashLine, Qt.DotLine, Qt.DashDotLine]
SYMBOLS = ["o", "s", "t", "d"]

#: (key, label) of the choices of drawn fiber types
DRAW_MODES = (("all", "All fiber types"), ("selected", "Selected columns"),
              ("checked", "Checked in the list"))

#: QSettings group of the view settings remembered between sessions
VIEW_GROUP = "curves"

LENGTHS = np.linspace(0.5, 1.8, 261)
TENDON_LENGTHS = np.linspace(0.95, 1.02, 141)


def color(i: int) -> str:
    """Colour of the fiber type in column *i*."""
    return PALETTE[i % len(PALETTE)]


def style(i: int) -> tuple[str, Qt.PenStyle, str]:
    """(colour, dash, mark symbol) of the fiber type in column *i*: distinct
    for the first ``len(PALETTE) * len(DASHES)`` (40) columns."""
    k = (i // len(PALETTE)) % len(DASHES)
    return color(i), DASHES[k], SYMBOLS[k]


def _pen(i: int, width: float = 2):
    c, dash, _s = style(i)
    return pg.mkPen(c, width=width, style=dash)


def _swatch(i: int) -> QIcon:
    """A short line in the fiber type's colour and dash, for the list."""
    pm = QPixmap(28, 12)
    pm.fill(Qt.transparent)
    p = QPainter(pm)
    c, dash, _s = style(i)
    pen = QPen(QColor(c))
    pen.setWidth(2)
    pen.setStyle(dash)
    p.setPen(pen)
    p.drawLine(1, 6, 27, 6)
    p.end()
    return QIcon(pm)


class _Sample(pg.ItemSample):
    """A legend sample that does not hide anything when clicked."""

    def mouseClickEvent(self, event):
        event.ignore()


class _CurvePool:
    """Reused data items of one plot: :meth:`show` hands each spec to an
    existing item (touching it only when its data or style changed),
    creates items only when more are needed and removes the surplus."""

    def __init__(self, plot_item):
        self.plot_item = plot_item
        self.items: list = []
        self.keys: list = []

    def show(self, specs) -> None:
        """specs: [(name, x, y, style_key, opts)] in drawing order."""
        for k, (name, x, y, skey, opts) in enumerate(specs):
            y = np.asarray(y, float)
            if k < len(self.items):
                item = self.items[k]
                old = self.keys[k]
                if (old[0] == name and old[1] == skey and np.array_equal(old[2], x, equal_nan=True)
                        and np.array_equal(old[3], y, equal_nan=True)):
                    continue
                if old[0] != name or old[1] != skey:
                    item.opts["name"] = name
                    item.setData(x, y, **opts)
                else:
                    item.setData(x, y)
                self.keys[k] = (name, skey, x, y)
            else:
                item = pg.PlotDataItem(x, y, name=name, connect="finite", **opts)
                self.plot_item.addItem(item)
                if self.plot_item.legend is not None:
                    self.plot_item.legend.removeItem(item)
                self.items.append(item)
                self.keys.append((name, skey, x, y))
        for item in self.items[len(specs):]:
            self.plot_item.removeItem(item)
        del self.items[len(specs):]
        del self.keys[len(specs):]


class CurvesPanel(QWidget):
    """Five plots of the drawn fiber types and their legend, redrawn by
    :meth:`update_curves`; :attr:`plot_area` holds the plots only (what an
    export shows)."""

    #: emitted when a control (Af length, Lmax, drawn set) changes: the owner redraws
    controlsChanged = Signal()

    TITLES = {
        "fl": ("Force-length", "L (L0)", "FL"),
        "fv": ("Force-velocity at L0", "V (L0/s)", "FV"),
        "af": ("Activation-frequency", "firing rate (pps)", "Af"),
        "passive": ("Passive: PE1 + PE2", "L (L0)", "force (F0)"),
        "tendon": ("Tendon (SE)", "Lse (L0T)", "force (F0)"),
    }

    def __init__(self, parent=None):
        super().__init__(parent)
        self.last_draw_ms = 0.0
        self.drawn: list[int] = []
        self.plots: dict[str, pg.PlotWidget] = {}
        self.plot_area = QWidget()
        self.plot_area.setObjectName("curves_plot_area")
        grid = QGridLayout(self.plot_area)
        grid.setContentsMargins(0, 0, 0, 0)
        grid.setSpacing(4)
        places = {"fl": (0, 0), "fv": (0, 1), "af": (0, 2), "passive": (1, 0), "tendon": (1, 1)}
        for key, (title, xl, yl) in self.TITLES.items():
            w = pg.PlotWidget()
            w.setBackground("w")
            item = w.getPlotItem()
            item.setTitle(title, color="k", size="10pt")
            for ax, text in (("bottom", xl), ("left", yl)):
                a = item.getAxis(ax)
                a.setPen("k")
                a.setTextPen("k")
                a.setLabel(text, color="k")
            item.showGrid(x=True, y=True, alpha=0.25)
            w.setMinimumSize(240, 180)
            w.setObjectName(f"plot_{key}")
            self.plots[key] = w
            grid.addWidget(w, *places[key])
        self.plots["passive"].getPlotItem().addLegend(offset=(5, 5), labelTextColor="k",
                                                      brush=pg.mkBrush(255, 255, 255, 200))
        self.plots["passive"].getPlotItem().setYRange(-0.5, 2.0, padding=0)
        # FL and Af lie in [0, 1] over known abscissae: fixed ranges, no
        # bounds of every curve to gather at each redraw
        self.plots["fl"].getPlotItem().setRange(xRange=(LENGTHS[0], LENGTHS[-1]), yRange=(0, 1.05))
        self.plots["af"].getPlotItem().setYRange(0, 1.05)
        self.plots["af"].getPlotItem().enableAutoRange(y=False)
        self._af_top = None
        self._af_title = ""

        # the legend of the fiber types: a view of its own, exported with the plots
        self.legend_view = pg.GraphicsLayoutWidget()
        self.legend_view.setObjectName("curves_legend")
        self.legend_view.setBackground("w")
        self.legend_view.setMinimumSize(240, 180)
        self.legend_view.ci.setContentsMargins(4, 4, 4, 4)
        self.legend_title = pg.LabelItem("Fiber types", color="k", size="10pt")
        self.legend_view.addItem(self.legend_title, row=0, col=0)
        self.legend = pg.LegendItem(labelTextColor="k", labelTextSize="8pt", sampleType=_Sample,
                                    verSpacing=-4, horSpacing=8)
        self.legend_view.addItem(self.legend, row=1, col=0)
        self.legend_view.ci.layout.setRowStretchFactor(2, 1)
        self.legend_view.addItem(pg.GraphicsWidget(), row=2, col=0)
        grid.addWidget(self.legend_view, 1, 2)
        self._legend_key = None

        self.pools = {key: _CurvePool(self.plots[key].getPlotItem()) for key in ("fl", "fv", "af")}
        self.mark_pools = {key: _CurvePool(self.plots[key].getPlotItem()) for key in ("fv", "af")}
        self.pe1 = self._fixed("passive", pg.mkPen("#444444", width=2), legend=True)
        self.pe2 = self._fixed("passive", pg.mkPen("#444444", width=2, style=Qt.DashLine), legend=True)
        self.se = self._fixed("tendon", pg.mkPen("#444444", width=2))

        # controls
        self.draw_mode = QComboBox()
        self.draw_mode.setObjectName("draw_mode")
        for key, label in DRAW_MODES:
            self.draw_mode.addItem(label, key)
        self.draw_mode.setToolTip("Which fiber types the curves show: all of them, the columns selected "
                                  "in the table, or the ones checked in the list at the right")
        self.draw_mode.currentIndexChanged.connect(lambda _i: self.controlsChanged.emit())
        self.af_length = QDoubleSpinBox()
        self.af_length.setObjectName("af_length")
        self.af_length.setRange(0.5, 1.8)
        self.af_length.setSingleStep(0.05)
        self.af_length.setDecimals(2)
        self.af_length.setValue(1.0)
        self.af_length.setSuffix(" L0")
        self.af_length.setToolTip("Fascicle length (L0) at which the activation-frequency curves are drawn")
        self.lmax = QDoubleSpinBox()
        self.lmax.setObjectName("lmax")
        self.lmax.setRange(0.8, 2.0)
        self.lmax.setSingleStep(0.05)
        self.lmax.setDecimals(2)
        self.lmax.setValue(1.0)
        self.lmax.setSuffix(" L0")
        self.lmax.setToolTip("Lmax (L0) of the muscle for the PE1 curve (a muscle property; "
                             "typically 1.0 to 1.4)")
        self.af_length.valueChanged.connect(self.controlsChanged)
        self.lmax.valueChanged.connect(self.controlsChanged)
        self.export_button = QPushButton("Export curves...")
        self.export_button.setObjectName("export_curves")
        self.export_button.setToolTip("Save the plots as a PNG or SVG picture, or their data as CSV")

        controls = QHBoxLayout()
        controls.addWidget(QLabel("Draw:"))
        controls.addWidget(self.draw_mode)
        controls.addSpacing(12)
        controls.addWidget(QLabel("Af at L ="))
        controls.addWidget(self.af_length)
        controls.addSpacing(12)
        controls.addWidget(QLabel("PE1 with Lmax ="))
        controls.addWidget(self.lmax)
        controls.addStretch(1)
        controls.addWidget(self.export_button)

        # the list of fiber types: check the ones to draw
        self.type_list = QListWidget()
        self.type_list.setObjectName("drawn_types")
        self.type_list.setIconSize(QSize(28, 12))
        self.type_list.setToolTip("Check the fiber types to draw (the drawing switches to 'Checked in "
                                  "the list'); grey: not drawn now")
        self.type_list.itemChanged.connect(self._check_toggled)
        self._list_key = None
        self._filling = False
        #: fiber-type names unchecked in the list (remembered; new names start checked)
        self._unchecked: set[str] = set()
        self._app_name = ""
        self.note = QLabel("")
        self.note.setObjectName("curves_note")
        self.note.setWordWrap(True)
        info = QLabel("Marks: V0.5 on FV, f0.5 on Af. Passive and tendon curves belong to the "
                      "database.")
        info.setWordWrap(True)
        side = QVBoxLayout()
        side.setContentsMargins(0, 0, 0, 0)
        side.addWidget(QLabel("Fiber types to draw:"))
        side.addWidget(self.type_list, 1)
        side.addWidget(self.note)
        side.addWidget(info)
        side_w = QWidget()
        side_w.setLayout(side)
        side_w.setMaximumWidth(180)

        body = QHBoxLayout()
        body.setContentsMargins(0, 0, 0, 0)
        body.addWidget(self.plot_area, 1)
        body.addWidget(side_w)

        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addLayout(controls)
        lay.addLayout(body, 1)

    def _fixed(self, key, pen, legend=False):
        item = pg.PlotDataItem([], [], pen=pen, name="", connect="finite")
        pi = self.plots[key].getPlotItem()
        pi.addItem(item)
        if not legend and pi.legend is not None:
            pi.legend.removeItem(item)
        return item

    # ------------------------------------------------------------------ view settings
    def remember(self, app_name: str) -> None:
        """Restore the view settings of *app_name*'s last session (the drawn
        set, the names unchecked in the list, Af's length, PE1's Lmax) and
        remember every later change (QSettings)."""
        self._app_name = app_name
        s = app_settings(app_name)
        s.beginGroup(VIEW_GROUP)
        mode = s.value("draw", "all")
        unchecked = s.value("unchecked", [])
        af, lmax = s.value("af_length", None), s.value("lmax", None)
        s.endGroup()
        if isinstance(unchecked, str):
            unchecked = [unchecked]
        self._unchecked = {str(n) for n in (unchecked or []) if n}
        self.blockSignals(True)
        try:
            if self.draw_mode.findData(mode) >= 0:
                self.set_mode(mode)
            for spin, v in ((self.af_length, af), (self.lmax, lmax)):
                try:
                    spin.setValue(float(v))
                except (TypeError, ValueError):
                    pass
        finally:
            self.blockSignals(False)
        self.controlsChanged.connect(self._save_view)

    def _save_view(self) -> None:
        if not self._app_name:
            return
        s = app_settings(self._app_name)
        s.beginGroup(VIEW_GROUP)
        s.setValue("draw", self.mode())
        s.setValue("unchecked", sorted(self._unchecked))
        s.setValue("af_length", self.af_length.value())
        s.setValue("lmax", self.lmax.value())
        s.endGroup()
        s.sync()

    # ------------------------------------------------------------------ drawn set
    def mode(self) -> str:
        return self.draw_mode.currentData()

    def set_mode(self, key: str) -> None:
        self.draw_mode.setCurrentIndex(self.draw_mode.findData(key))

    def checked(self) -> list[int]:
        """Columns checked in the list."""
        return [k for k in range(self.type_list.count())
                if self.type_list.item(k).checkState() == Qt.Checked]

    def set_checked(self, columns) -> None:
        """Check exactly *columns* in the list (the drawing follows in 'checked' mode)."""
        columns = set(columns)
        self._filling = True
        try:
            for k in range(self.type_list.count()):
                it = self.type_list.item(k)
                it.setCheckState(Qt.Checked if k in columns else Qt.Unchecked)
                (self._unchecked.discard if k in columns else self._unchecked.add)(it.text())
        finally:
            self._filling = False
        self.controlsChanged.emit()

    def drawn_columns(self, n: int, selected) -> list[int]:
        """Columns to draw among *n* fiber types, *selected* being the table's
        selected columns (empty: none selected)."""
        mode = self.mode()
        if mode == "selected" and selected:
            return [i for i in selected if 0 <= i < n]
        if mode == "checked":
            return [i for i in self.checked() if i < n]
        return list(range(n))

    def _check_toggled(self, item) -> None:
        if self._filling:
            return
        if item is not None:
            (self._unchecked.discard if item.checkState() == Qt.Checked else self._unchecked.add)(item.text())
        if self.mode() != "checked":
            self.set_mode("checked")   # emits controlsChanged
        else:
            self.controlsChanged.emit()

    def _fill_list(self, names) -> None:
        """One checkable entry per fiber type; check states kept by name."""
        key = tuple(names)
        if key == self._list_key:
            return
        old = {}
        for k in range(self.type_list.count()):
            it = self.type_list.item(k)
            old.setdefault(it.text(), it.checkState())
        self._filling = True
        try:
            self.type_list.clear()
            for i, name in enumerate(names):
                it = QListWidgetItem(_swatch(i), name)
                it.setFlags(it.flags() | Qt.ItemIsUserCheckable)
                it.setCheckState(old.get(name, Qt.Unchecked if name in self._unchecked else Qt.Checked))
                self.type_list.addItem(it)
        finally:
            self._filling = False
        self._list_key = key

    def _mark_drawn(self, drawn) -> None:
        drawn = set(drawn)
        self._filling = True   # a changed colour is an itemChanged too
        try:
            for k in range(self.type_list.count()):
                it = self.type_list.item(k)
                colour = QColor("black") if k in drawn else QColor("#999999")
                if it.foreground().color() != colour:
                    it.setForeground(colour)
        finally:
            self._filling = False

    def _update_legend(self, entries) -> None:
        """entries: [(column, name)] drawn; rebuilt only when they change."""
        key = tuple(entries)
        if key == self._legend_key:
            return
        self.legend.clear()
        n = len(entries)
        self.legend.setColumnCount(1 if n <= 10 else 2 if n <= 20 else 3)
        for i, name in entries:
            self.legend.addItem(_Sample(pg.PlotDataItem([], [], pen=_pen(i))), name)
        self.legend_title.setText("Fiber types" if n else "No fiber type drawn", color="k", size="10pt")
        self._legend_key = key

    # ------------------------------------------------------------------ drawing
    def update_curves(self, db, selected) -> None:
        """Redraw every plot for *db*, *selected* being the table's selected
        columns (used in 'selected' mode)."""
        t0 = time.perf_counter()
        names = [ft.name or f"column {i + 1}" for i, ft in enumerate(db.fiber_types)]
        self._fill_list(names)
        indices = self.drawn_columns(len(db.fiber_types), list(selected))
        self.drawn = indices
        self._mark_drawn(indices)
        fts = [(i, db.fiber_types[i]) for i in indices]
        L_af = self.af_length.value()
        title = f"Activation-frequency at L = {L_af:g} L0"
        if title != self._af_title:
            self.plots["af"].getPlotItem().setTitle(title, color="k", size="10pt")
            self._af_title = title
        velocities = curves.velocity_range([ft for _i, ft in fts])
        freqs = curves.frequency_range([ft for _i, ft in fts])
        if freqs[-1] != self._af_top:
            self.plots["af"].getPlotItem().setXRange(0, freqs[-1])
            self._af_top = freqs[-1]
        specs = {"fl": [], "fv": [], "af": []}
        marks = {"fv": [], "af": []}
        for i, ft in fts:
            name = names[i]
            c, _dash, sym = style(i)
            opts = {"pen": _pen(i)}
            skey = i
            specs["fl"].append((name, LENGTHS, curves.force_length(ft, LENGTHS), skey, opts))
            specs["fv"].append((f"FV {name}", velocities, curves.force_velocity(ft, velocities, 1.0),
                                skey, opts))
            specs["af"].append((f"Af {name}", freqs, curves.activation_frequency_pps(ft, freqs, L_af),
                                skey, opts))
            mark = {"pen": None, "symbol": sym, "symbolSize": 9, "symbolBrush": c, "symbolPen": "k"}
            # a mark only where its curve has a value: a type whose coefficients are all 0 has
            # none (and a scatter of NaN alone makes pyqtgraph's bounds warn 'All-NaN slice')
            if ft.v05 < 0 and np.isfinite(ft.v05):
                x = np.array([float(ft.v05)])
                y = np.asarray(curves.force_velocity(ft, x, 1.0), float)
                if np.isfinite(y).all():
                    marks["fv"].append((f"V0.5 {name}", x, y, skey, mark))
            if ft.f05 > 0 and np.isfinite(ft.f05):
                x = np.array([float(ft.f05)])
                y = np.asarray(curves.activation_frequency_pps(ft, x, L_af), float)
                if np.isfinite(y).all():
                    marks["af"].append((f"f0.5 {name}", x, y, skey, mark))
        for key, pool in self.pools.items():
            pool.show(specs[key])
        for key, pool in self.mark_pools.items():
            pool.show(marks[key])
        g = db.general
        lmax = self.lmax.value()
        self._set(self.pe1, LENGTHS, curves.passive_pe1(g, LENGTHS, Lmax=lmax), f"PE1 (Lmax {lmax:g})")
        self._set(self.pe2, LENGTHS, curves.passive_pe2(g, LENGTHS), "PE2")
        self._set(self.se, TENDON_LENGTHS, curves.tendon(g, TENDON_LENGTHS), "SE")
        self._update_legend([(i, names[i]) for i in indices])
        n = len(fts)
        self.note.setText(f"{n} of {len(names)} fiber type{'s' if len(names) != 1 else ''} drawn")
        self.last_draw_ms = 1000 * (time.perf_counter() - t0)

    def _set(self, item, x, y, name) -> None:
        y = np.asarray(y, float)
        old = item.getData()[1]
        if item.name() == name and old is not None and np.array_equal(old, y, equal_nan=True):
            return
        if item.name() != name:
            item.opts["name"] = name
            legend = self.plots["passive"].getPlotItem().legend
            label = legend.getLabel(item) if item in (self.pe1, self.pe2) else None
            if label is not None:
                label.setText(name)
        item.setData(x, y)

    # ------------------------------------------------------------------
    def curves(self):
        """(plot: name, x, y) of every drawn curve, for CSV export and tests."""
        out = []
        for key, w in self.plots.items():
            for c in w.getPlotItem().listDataItems():
                x, y = c.getData()
                if x is None or y is None or not c.isVisible():
                    continue
                out.append((f"{key}: {c.name()}", np.asarray(x, float), np.asarray(y, float)))
        return out

    def curve(self, key: str, name: str):
        """(x, y) of the curve *name* on plot *key*, or None."""
        for c in self.plots[key].getPlotItem().listDataItems():
            if c.name() == name:
                return c.getData()
        return None

    def export(self, path) -> None:
        """Export as .png, .svg (a picture of the plots and the legend) or .csv (their data)."""
        ext = os.path.splitext(str(path))[1].lower()
        if ext == ".png":
            export_widget_png(self.plot_area, path)
        elif ext == ".svg":
            export_widget_svg(self.plot_area, path, title="Fiber-type curves")
        elif ext == ".csv":
            export_csv(self.curves(), path)
        else:
            raise ValueError(f"{path}: export as .png, .svg or .csv")
