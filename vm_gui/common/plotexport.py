"""Export a pyqtgraph plot as PNG, SVG or CSV.

SVG goes through QSvgGenerator (pyqtgraph's SVGExporter fails on current
versions, pyqtgraph issue #3485); CSV writes every visible curve's x, y.
"""
from __future__ import annotations

import csv
import os

import numpy as np
from PySide6.QtCore import QPoint, QRect, QSize
from PySide6.QtGui import QPainter
from PySide6.QtSvg import QSvgGenerator
from PySide6.QtWidgets import QGraphicsView

from vm_core.io.atomic import atomic_path


def curves_of(plot_widget):
    """(name, x, y) of every data item of a PlotWidget or PlotItem."""
    item = plot_widget.getPlotItem() if hasattr(plot_widget, "getPlotItem") else plot_widget
    out = []
    for i, c in enumerate(item.listDataItems()):
        x, y = c.getData()
        if x is None or y is None:
            continue
        name = c.name() or f"curve {i + 1}"
        out.append((name, np.asarray(x, float), np.asarray(y, float)))
    return out


def export_csv(curves, path) -> None:
    """Write curves [(name, x, y)] as columns name_x, name_y (padded with blanks)."""
    n = max((len(x) for _n, x, _y in curves), default=0)
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            header = []
            for name, *_ in curves:
                header += [f"{name} x", f"{name} y"]
            w.writerow(header)
            for k in range(n):
                row = []
                for _n, x, y in curves:
                    row += [repr(float(x[k])), repr(float(y[k]))] if k < len(x) else ["", ""]
                w.writerow(row)


def export_widget_png(widget, path, size: QSize | None = None) -> None:
    if size is not None:
        widget.resize(size)
    with atomic_path(path) as tmp:
        if not widget.grab().save(tmp, "PNG"):
            raise OSError(f"could not write {path}")


def export_widget_svg(widget, path) -> None:
    with atomic_path(path) as tmp:
        gen = QSvgGenerator()
        gen.setFileName(tmp)
        sz = widget.size()
        gen.setSize(sz)
        gen.setViewBox(QRect(0, 0, sz.width(), sz.height()))
        gen.setTitle("Virtual Muscle plot")
        p = QPainter(gen)
        try:
            if isinstance(widget, QGraphicsView):
                widget.render(p)
            else:  # a plain QWidget (e.g. a panel of plots): PySide6 needs the offset
                widget.render(p, QPoint(0, 0))
        finally:
            p.end()


def export_plot(plot_widget, path) -> None:
    """Export *plot_widget* by extension: .png, .svg or .csv."""
    ext = os.path.splitext(str(path))[1].lower()
    if ext == ".png":
        export_widget_png(plot_widget, path)
    elif ext == ".svg":
        export_widget_svg(plot_widget, path)
    elif ext == ".csv":
        export_csv(curves_of(plot_widget), path)
    else:
        raise ValueError(f"{path}: export as .png, .svg or .csv")


EXPORT_FILTER = "PNG image (*.png);;SVG drawing (*.svg);;CSV data (*.csv)"
