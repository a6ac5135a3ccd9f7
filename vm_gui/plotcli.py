"""Rendering of ``virtual-muscle plot`` pictures (pyqtgraph, offscreen).

Imported only when ``plot`` writes a .png or .svg, so the rest of the
command line needs no Qt.
"""
from __future__ import annotations

import os


def render(result, path: str, title: str = "", width: int = 900, height: int = 600) -> None:
    """Draw a :class:`vm_core.protocols.ProtocolResult` and save it as PNG or SVG."""
    os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
    from PySide6.QtWidgets import QApplication
    import pyqtgraph as pg

    from vm_gui.common.plotexport import export_plot

    app = QApplication.instance() or QApplication([])
    pg.setConfigOptions(antialias=True, background="w", foreground="k")
    w = pg.PlotWidget(title=title)
    w.resize(width, height)
    w.showGrid(x=True, y=True, alpha=0.3)
    w.addLegend()
    if result.is_sweep:
        w.plot(result.x, result.y, pen=pg.mkPen("#1f77b4", width=2), symbol="o", symbolSize=6,
               symbolBrush="#1f77b4", name="total")
        if result.passive is not None:
            w.plot(result.x, result.passive, pen=pg.mkPen("#555555", width=2, style=pg.QtCore.Qt.DashLine),
                   name="passive")
        w.setLabel("bottom", result.x_label)
        w.setLabel("left", result.y_label)
    else:
        w.plot(result.time, result.force, pen=pg.mkPen("#1f77b4", width=2), name="force (N)")
        w.setLabel("bottom", "time (s)")
        w.setLabel("left", "force (N)")
    w.show()
    app.processEvents()
    export_plot(w, path)
    w.close()
