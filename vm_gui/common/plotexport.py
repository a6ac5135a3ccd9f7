"""Export pyqtgraph plots as PNG, SVG or CSV.

Pictures show the plots only (never the controls around them): every
pyqtgraph view inside an *area* widget is painted at its place in the area,
clipped to its own rectangle, with pyqtgraph's export mode on (so that
symbols are drawn as vector shapes, not pasted pixmaps).  SVG goes through
QSvgGenerator in SVG 1.1 mode, which writes the clip paths (pyqtgraph's
SVGExporter fails on current versions, pyqtgraph issue #3485; SVG Tiny 1.2,
QSvgGenerator's default, has no clip paths, so curves ran across
neighbouring plots).  CSV writes every visible curve's x, y.
"""
from __future__ import annotations

import csv
import os
import re

import numpy as np
from PySide6.QtCore import QPoint, QRect, QRectF, QSize, Qt
from PySide6.QtGui import QColor, QImage, QPainter, QPainterPath, QTransform
from PySide6.QtSvg import QSvgGenerator
from PySide6.QtWidgets import QGraphicsItem, QGraphicsView, QStyleOptionGraphicsItem, QWidget

from vm_core.io.atomic import atomic_path


def curves_of(plot_widget):
    """(name, x, y) of every visible data item of a PlotWidget or PlotItem."""
    item = plot_widget.getPlotItem() if hasattr(plot_widget, "getPlotItem") else plot_widget
    out = []
    for i, c in enumerate(item.listDataItems()):
        if not c.isVisible():
            continue
        x, y = c.getData()
        if x is None or y is None:
            continue
        name = c.name() or f"curve {i + 1}"
        out.append((name, np.asarray(x, float), np.asarray(y, float)))
    return out


def export_csv(curves, path, header=None) -> None:
    """Write curves [(name, x, y)] as columns (padded with blanks).

    Parameters
    ----------
    curves : list of (name, x, y)
    path : str
    header : list of str, optional
        Two column titles per curve (with their units); default
        ``"<name> x", "<name> y"``.
    """
    n = max((len(x) for _n, x, _y in curves), default=0)
    if header is None:
        header = []
        for name, *_ in curves:
            header += [f"{name} x", f"{name} y"]
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.writer(f)
            w.writerow(header)
            for k in range(n):
                row = []
                for _n, x, y in curves:
                    row += [repr(float(x[k])), repr(float(y[k]))] if k < len(x) else ["", ""]
                w.writerow(row)


def plot_views(area: QWidget) -> list[QGraphicsView]:
    """The visible pyqtgraph views of *area* (itself, or its descendants)."""
    if isinstance(area, QGraphicsView):
        return [area]
    return [v for v in area.findChildren(QGraphicsView) if v.isVisibleTo(area) and v.width() > 0]


def _scene_items(view):
    return [i for i in view.scene().items() if hasattr(i, "setExportMode")]


def _clip_of(item, view_clip: QPainterPath) -> QPainterPath:
    """The scene area *item* may paint in: the view's, cut by every ancestor
    that clips its children (a ViewBox) and by the item's own clip."""
    clip = view_clip
    if item.flags() & QGraphicsItem.ItemClipsToShape:
        clip = clip.intersected(item.mapToScene(item.shape()))
    parent = item.parentItem()
    while parent is not None:
        if parent.flags() & QGraphicsItem.ItemClipsChildrenToShape:
            clip = clip.intersected(parent.mapToScene(parent.shape()))
        parent = parent.parentItem()
    return clip


def _paint_scene(view, painter: QPainter, target: QRectF, source: QRectF) -> None:
    """Paint the items of *view*'s scene one by one, bottom first, each with
    its clip set explicitly.  (QGraphicsScene.render leaves clips to
    save/restore, which Qt's SVG engine does not follow: a legend sample or
    an axis then inherited the clip of the text drawn before it.)"""
    world = painter.worldTransform()
    to_target = QTransform.fromTranslate(-source.left(), -source.top())
    to_target *= QTransform.fromScale(target.width() / max(source.width(), 1e-9),
                                      target.height() / max(source.height(), 1e-9))
    to_target *= QTransform.fromTranslate(target.left(), target.top())
    scene = view.scene()
    view_clip = QPainterPath()
    view_clip.addRect(source)
    option = QStyleOptionGraphicsItem()
    for item in scene.items(Qt.AscendingOrder):
        if not item.isVisible() or item.flags() & QGraphicsItem.ItemHasNoContents:
            continue
        clip = _clip_of(item, view_clip)
        if clip.isEmpty():
            continue
        painter.save()
        try:
            painter.setWorldTransform(to_target * world)
            painter.setClipPath(clip)
            painter.setWorldTransform(item.sceneTransform() * to_target * world)
            painter.setOpacity(item.effectiveOpacity())
            option.exposedRect = item.boundingRect()
            item.paint(painter, option, None)
        finally:
            painter.restore()


def paint_views(area: QWidget, painter: QPainter) -> None:
    """Paint every plot view of *area* at its place, each clipped to itself."""
    painter.fillRect(QRect(QPoint(0, 0), area.size()), QColor("white"))
    views = plot_views(area)
    # pyqtgraph updates ranges and view matrices just before painting; twice,
    # so that a range passed on to a linked plot is applied there too
    for _ in range(2):
        for view in views:
            if hasattr(view.scene(), "prepareForPaint"):
                view.scene().prepareForPaint()
    for view in views:
        offset = view.mapTo(area, QPoint(0, 0)) if view is not area else QPoint(0, 0)
        target = QRectF(0, 0, view.viewport().width(), view.viewport().height())
        source = view.mapToScene(view.viewport().rect()).boundingRect()
        items = _scene_items(view)
        painter.save()
        try:
            painter.translate(offset)
            painter.fillRect(target, view.backgroundBrush())
            for i in items:
                i.setExportMode(True, {"painter": painter, "antialias": True})
            _paint_scene(view, painter, target, source)
        finally:
            for i in items:
                i.setExportMode(False)
            painter.restore()


def render_image(area: QWidget, scale: float = 1.0) -> QImage:
    """The plots of *area* as an image (*scale* times its size)."""
    size = area.size() * scale
    img = QImage(size, QImage.Format_ARGB32)
    img.fill(QColor("white"))
    p = QPainter(img)
    try:
        p.setRenderHint(QPainter.Antialiasing)
        p.setRenderHint(QPainter.TextAntialiasing)
        p.scale(scale, scale)
        paint_views(area, p)
    finally:
        p.end()
    return img


def export_widget_png(widget, path, size: QSize | None = None, scale: float = 1.0) -> None:
    """Write the plots of *widget* as PNG (*scale* times its size on screen)."""
    if size is not None:
        widget.resize(size)
    with atomic_path(path) as tmp:
        if not render_image(widget, scale).save(tmp, "PNG"):
            raise OSError(f"could not write {path}")


_NUM = r"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?"
_GROUP = re.compile(r'(<g [^>]*?) transform="matrix\(([^)]*)\)"([^>]*>)(.*?)(</g>)', re.S)


def _map_pairs(text, a, d, e, f):
    nums = re.findall(_NUM, text)
    if len(nums) % 2:
        return None
    out = []
    for k in range(0, len(nums), 2):
        out.append(f"{a * float(nums[k]) + e:.6g},{d * float(nums[k + 1]) + f:.6g}")
    return out


def _flatten_group(m):
    """A group of lines and shapes drawn with cosmetic (non-scaling) pens
    under a scaling matrix: the matrix applied to the coordinates instead.
    Viewers that ignore ``vector-effect`` (librsvg, for one) would scale the
    stroke width by the data-to-pixel factor and fill the plot with ink."""
    head, matrix, rest, body, end = m.groups()
    try:
        a, b, c, d, e, f = (float(v) for v in matrix.split(","))
    except ValueError:
        return m.group(0)
    if b != 0 or c != 0 or "<text" in body or "<image" in body:
        return m.group(0)

    def poly(pm):
        pairs = _map_pairs(pm.group(2), a, d, e, f)
        if pairs is None:
            raise ValueError
        return f'{pm.group(1)}{" ".join(pairs)} {pm.group(3)}'

    def path(pm):
        data = pm.group(2)
        if re.search(r"[A-DF-Za-df-z]", data.replace("M", "").replace("L", "").replace("C", "").replace("Z", "")):
            raise ValueError     # a command other than M L C Z: leave the group alone
        out = []
        for part in re.split(r"([MLCZ])", data):
            if part in ("M", "L", "C", "Z"):
                out.append(part)
            elif part.strip(" ,"):
                pairs = _map_pairs(part, a, d, e, f)
                if pairs is None:
                    raise ValueError
                out.append(" ".join(pairs) + " ")
        return f'{pm.group(1)}{"".join(out)}{pm.group(3)}'

    def rect(rm):
        x, y, w, h = (float(v) for v in rm.groups()[1:5])
        x0, x1 = sorted((a * x + e, a * (x + w) + e))
        y0, y1 = sorted((d * y + f, d * (y + h) + f))
        return f'{rm.group(1)}x="{x0:.6g}" y="{y0:.6g}" width="{x1 - x0:.6g}" height="{y1 - y0:.6g}"'

    try:
        body = re.sub(r'(<polyline[^>]*points=")([^"]*)(")', poly, body)
        body = re.sub(r'(<polygon[^>]*points=")([^"]*)(")', poly, body)
        body = re.sub(r'(<path[^>]*\sd=")([^"]*)(")', path, body)
        body = re.sub(rf'(<rect[^>]*?)x="({_NUM})" y="({_NUM})" width="({_NUM})" height="({_NUM})"',
                      rect, body)
    except ValueError:
        return m.group(0)
    return f"{head}{rest}{body}{end}"


def _portable_svg(text: str) -> str:
    """Qt's SVG made to look the same in every viewer: coordinates instead of
    scaling matrices under cosmetic pens.  (Qt's own QSvgRenderer ignores
    clip paths: browsers, Inkscape and librsvg apply them.)"""
    return _GROUP.sub(_flatten_group, text)


def export_widget_svg(widget, path, title: str = "Virtual Muscle plot") -> None:
    """Write the plots of *widget* as SVG 1.1, each plot clipped to itself."""
    with atomic_path(path) as tmp:
        gen = QSvgGenerator(QSvgGenerator.SvgVersion.Svg11)
        gen.setFileName(tmp)
        sz = widget.size()
        gen.setSize(sz)
        gen.setViewBox(QRect(0, 0, sz.width(), sz.height()))
        # the widget's own resolution: text then keeps the size and place it has on screen
        gen.setResolution(widget.logicalDpiX())
        gen.setTitle(title)
        p = QPainter()
        if not p.begin(gen):
            raise OSError(f"could not write {path}")
        try:
            paint_views(widget, p)
        finally:
            p.end()
            del gen        # closes the file
        with open(tmp, encoding="utf-8") as fh:
            text = fh.read()
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(_portable_svg(text))


def export_plot(plot_widget, path) -> None:
    """Export *plot_widget* (a plot, or an area holding plots) by extension:
    .png, .svg or .csv."""
    ext = os.path.splitext(str(path))[1].lower()
    if ext == ".png":
        export_widget_png(plot_widget, path)
    elif ext == ".svg":
        export_widget_svg(plot_widget, path)
    elif ext == ".csv":
        curves = []
        for v in plot_views(plot_widget):
            if hasattr(v, "getPlotItem"):
                curves += curves_of(v)
        export_csv(curves, path)
    else:
        raise ValueError(f"{path}: export as .png, .svg or .csv")


EXPORT_FILTER = "PNG image (*.png);;SVG drawing (*.svg);;CSV data (*.csv)"
