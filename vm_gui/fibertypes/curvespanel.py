"""Live curves of the fiber types (pyqtgraph): FL, FV, Af, passive, tendon.

The numbers come from :mod:`vm_core.curves`; this panel only draws them.
"""
from __future__ import annotations

import os
import time

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (QDoubleSpinBox, QGridLayout, QHBoxLayout, QLabel, QPushButton,
                               QVBoxLayout, QWidget)

from vm_core import curves
from vm_gui.common.plotexport import export_csv, export_widget_png, export_widget_svg

PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
           "#17becf", "#7f7f7f", "#bcbd22"]

LENGTHS = np.linspace(0.5, 1.8, 261)
TENDON_LENGTHS = np.linspace(0.95, 1.02, 141)


def color(i: int) -> str:
    return PALETTE[i % len(PALETTE)]


class CurvesPanel(QWidget):
    """Five plots of the selected fiber types, redrawn by :meth:`update_curves`."""

    #: emitted when a control (Af length, Lmax) changes: the owner redraws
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
        self.plots: dict[str, pg.PlotWidget] = {}
        grid = QGridLayout()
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
            w.setMinimumSize(260, 190)
            w.setObjectName(f"plot_{key}")
            self.plots[key] = w
            grid.addWidget(w, *places[key])
        self.plots["fl"].getPlotItem().addLegend(offset=(-5, 5), labelTextColor="k",
                                                 brush=pg.mkBrush(255, 255, 255, 200))
        self.plots["passive"].getPlotItem().addLegend(offset=(5, 5), labelTextColor="k",
                                                      brush=pg.mkBrush(255, 255, 255, 200))

        # controls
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
        self.export_button.setToolTip("Save these curves as a PNG or SVG picture, or their data as CSV")
        self.note = QLabel("")
        self.note.setObjectName("curves_note")

        controls = QHBoxLayout()
        controls.addWidget(QLabel("Af at L ="))
        controls.addWidget(self.af_length)
        controls.addSpacing(12)
        controls.addWidget(QLabel("PE1 with Lmax ="))
        controls.addWidget(self.lmax)
        controls.addStretch(1)
        controls.addWidget(self.export_button)

        # the tendon plot shares the last row with an explanation
        info = QLabel("Curves of the selected fiber types (all when none is selected).\n"
                      "Marks: V0.5 on FV, f0.5 on Af.\nPassive and tendon curves belong to the "
                      "database.")
        info.setWordWrap(True)
        info.setAlignment(Qt.AlignTop | Qt.AlignLeft)
        side = QVBoxLayout()
        side.addWidget(info)
        side.addWidget(self.note)
        side.addStretch(1)
        grid.addLayout(side, 1, 2)

        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addLayout(controls)
        lay.addLayout(grid, 1)
        self.plot_area = self

    # ------------------------------------------------------------------
    def update_curves(self, db, indices) -> None:
        """Redraw every plot for fiber types *indices* of *db*."""
        t0 = time.perf_counter()
        fts = [(i, db.fiber_types[i]) for i in indices if 0 <= i < len(db.fiber_types)]
        for w in self.plots.values():
            w.getPlotItem().clear()
        L_af = self.af_length.value()
        self.plots["af"].getPlotItem().setTitle(f"Activation-frequency at L = {L_af:g} L0",
                                                color="k", size="10pt")
        velocities = curves.velocity_range([ft for _i, ft in fts])
        freqs = curves.frequency_range([ft for _i, ft in fts])
        for i, ft in fts:
            name = ft.name or f"column {i + 1}"
            pen = pg.mkPen(color(i), width=2)
            self._curve("fl", LENGTHS, curves.force_length(ft, LENGTHS), pen, name, legend=True)
            self._curve("fv", velocities, curves.force_velocity(ft, velocities, 1.0), pen, f"FV {name}")
            self._curve("af", freqs, curves.activation_frequency_pps(ft, freqs, L_af), pen, f"Af {name}")
            if ft.v05 < 0 and np.isfinite(ft.v05):
                y = curves.force_velocity(ft, np.array([ft.v05]), 1.0)
                self._mark("fv", ft.v05, y, i, f"V0.5 {name}")
            if ft.f05 > 0 and np.isfinite(ft.f05):
                y = curves.activation_frequency_pps(ft, np.array([ft.f05]), L_af)
                self._mark("af", ft.f05, y, i, f"f0.5 {name}")
        g = db.general
        lmax = self.lmax.value()
        pe1 = curves.passive_pe1(g, LENGTHS, Lmax=lmax)
        pe2 = curves.passive_pe2(g, LENGTHS)
        self._curve("passive", LENGTHS, pe1, pg.mkPen("#444444", width=2), f"PE1 (Lmax {lmax:g})",
                    legend=True)
        self._curve("passive", LENGTHS, pe2, pg.mkPen("#444444", width=2, style=Qt.DashLine), "PE2",
                    legend=True)
        self._curve("tendon", TENDON_LENGTHS, curves.tendon(g, TENDON_LENGTHS),
                    pg.mkPen("#444444", width=2), "SE")
        self.plots["passive"].getPlotItem().setYRange(-0.5, 2.0, padding=0)
        self.note.setText(f"{len(fts)} fiber type{'s' if len(fts) != 1 else ''} drawn")
        self.last_draw_ms = 1000 * (time.perf_counter() - t0)

    def _curve(self, key, x, y, pen, name, legend=False):
        item = pg.PlotDataItem(x, np.asarray(y, float), pen=pen, name=name, connect="finite")
        self.plots[key].getPlotItem().addItem(item)
        if not legend and self.plots[key].getPlotItem().legend is not None:
            self.plots[key].getPlotItem().legend.removeItem(item)
        return item

    def _mark(self, key, x, y, i, name):
        item = pg.PlotDataItem([float(x)], np.asarray(y, float), pen=None, symbol="o", symbolSize=9,
                               symbolBrush=color(i), symbolPen="k", name=name)
        self.plots[key].getPlotItem().addItem(item)
        if self.plots[key].getPlotItem().legend is not None:
            self.plots[key].getPlotItem().legend.removeItem(item)

    # ------------------------------------------------------------------
    def curves(self):
        """(plot: name, x, y) of every drawn curve, for CSV export and tests."""
        out = []
        for key, w in self.plots.items():
            for c in w.getPlotItem().listDataItems():
                x, y = c.getData()
                if x is None or y is None:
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
        """Export as .png, .svg (picture of the plots) or .csv (their data)."""
        ext = os.path.splitext(str(path))[1].lower()
        if ext == ".png":
            export_widget_png(self.plot_area, path)
        elif ext == ".svg":
            export_widget_svg(self.plot_area, path)
        elif ext == ".csv":
            export_csv(self.curves(), path)
        else:
            raise ValueError(f"{path}: export as .png, .svg or .csv")
