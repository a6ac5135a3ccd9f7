"""vm-fibertypes' curves: the drawn set, styles at 30 types, reused plot
items, and exports that show the plots only, clipped (issue 11, items 3, 12
and 13)."""
from __future__ import annotations

import re

import numpy as np
import pytest
from PySide6.QtCore import QPoint, Qt
from PySide6.QtGui import QImage
from PySide6.QtSvg import QSvgRenderer
from PySide6.QtWidgets import QApplication

from vm_core import curves, shipped
from vm_gui.common.plotexport import plot_views

from .fibertypes_fixtures import cell, edit_cell, make_window, trigger, window  # noqa: F401


def fl_names(w):
    return [n[4:] for n, *_ in w.curves.curves() if n.startswith("fl: ")]


def thirty_types():
    db = shipped.open_untitled(shipped.FELINE)
    k = 0
    while len(db.fiber_types) < 30:
        db.add_copy(k % 3)
        k += 1
    return db


def click_cell(qtbot, w, attr, col):
    view = w.table
    rect = view.visualRect(cell(w, attr, col))
    qtbot.mouseClick(view.viewport(), Qt.LeftButton, pos=rect.center())
    QApplication.processEvents()


# ---------------------------------------------------------------- item 12: the drawn set
def test_clicking_a_cell_keeps_every_type_drawn(qtbot, window):
    w = window
    click_cell(qtbot, w, "f05", 1)
    assert w.table.selectionModel().selectedIndexes()      # one cell selected
    assert fl_names(w) == ["SS", "S", "F"]
    assert w.curves.note.text() == "3 of 3 fiber types drawn"


def test_selected_columns_mode_follows_the_selection(qtbot, window):
    w = window
    w.curves.draw_mode.setCurrentIndex(w.curves.draw_mode.findData("selected"))
    click_cell(qtbot, w, "f05", 1)
    assert fl_names(w) == ["S"]
    assert [n for n, *_ in w.curves.curves() if n.startswith("fv: V0.5")] == ["fv: V0.5 S"]
    w.table.clearSelection()
    assert fl_names(w) == ["SS", "S", "F"]


def test_checking_in_the_list_draws_the_checked_types(qtbot, window):
    w = window
    lst = w.curves.type_list
    assert [lst.item(k).text() for k in range(lst.count())] == ["SS", "S", "F"]
    lst.item(0).setCheckState(Qt.Unchecked)         # as a click on its box does
    assert w.curves.mode() == "checked"
    assert fl_names(w) == ["S", "F"]
    # a checked set survives edits, and a renamed type keeps its place
    edit_cell(qtbot, w, "name", 1, "Slow")
    assert fl_names(w) == ["Slow", "F"]
    lst.item(2).setCheckState(Qt.Unchecked)
    assert fl_names(w) == ["Slow"]
    assert w.curves.legend_view.isVisible()
    assert [label.text for _s, label in w.curves.legend.items] == ["Slow"]
    w.curves.draw_mode.setCurrentIndex(w.curves.draw_mode.findData("all"))
    assert fl_names(w) == ["SS", "Slow", "F"]


def test_the_drawn_set_and_plot_settings_are_remembered(qtbot, make_window):
    """The drawn set (all / selected / checked, and what is unchecked), Af's
    length and PE1's Lmax come back in the next session (QSettings)."""
    w = make_window()
    assert w.curves.mode() == "all"                  # the first session: everything drawn
    w.curves.type_list.item(2).setCheckState(Qt.Unchecked)
    w.curves.af_length.setValue(1.25)
    w.curves.lmax.setValue(1.4)
    assert w.curves.mode() == "checked" and fl_names(w) == ["SS", "S"]
    w.close()
    w2 = make_window()
    c = w2.curves
    assert (c.mode(), c.af_length.value(), c.lmax.value()) == ("checked", 1.25, 1.4)
    assert fl_names(w2) == ["SS", "S"]
    assert c.curve("passive", "PE1 (Lmax 1.4)") is not None
    c.draw_mode.setCurrentIndex(c.draw_mode.findData("selected"))
    w2.close()
    assert make_window().curves.mode() == "selected"


def test_thirty_types_distinct_styles_and_readable_legend(make_window):
    w = make_window(thirty_types())
    fl = [c for c in w.curves.plots["fl"].getPlotItem().listDataItems()]
    assert len(fl) == 30
    styles = {(c.opts["pen"].color().name(), c.opts["pen"].style()) for c in fl}
    assert len(styles) == 30
    legend = w.curves.legend
    assert len(legend.items) == 30 and legend.columnCount == 3
    # the legend fits inside its own view (nothing cut off, nothing over a plot)
    view = w.curves.legend_view
    box = legend.mapRectToScene(legend.boundingRect())
    assert view.sceneRect().contains(box) or view.rect().contains(box.toRect())
    assert box.height() <= view.viewport().height()


# ---------------------------------------------------------------- item 13: items reused
def test_an_edit_reuses_the_plot_items(qtbot, make_window):
    w = make_window(thirty_types())
    before = {k: [id(c) for c in p.getPlotItem().listDataItems()] for k, p in w.curves.plots.items()}
    fv_before = w.curves.curve("fv", "FV S")[1].copy()
    edit_cell(qtbot, w, "name", 0, "Soleus")
    w.edit_fiber_field(0, "FL_omega", 1.3)
    after = {k: [id(c) for c in p.getPlotItem().listDataItems()] for k, p in w.curves.plots.items()}
    assert after == before
    x, y = w.curves.curve("fl", "Soleus")
    np.testing.assert_allclose(y, curves.force_length(w.db.fiber_types[0], x))
    np.testing.assert_array_equal(w.curves.curve("fv", "FV S")[1], fv_before)


# ---------------------------------------------------------------- item 3: exports
def test_png_export_shows_the_plots_only(window, tmp_path):
    w = window
    target = tmp_path / "c.png"
    w.prompts.add(str(target))
    trigger(w, "action_export_curves")
    img = QImage(str(target))
    area = w.curves.plot_area
    assert img.width() == area.width() and img.height() == area.height()
    assert area.height() < w.curves.height()        # the controls row is not in it
    assert w.curves.export_button.parent() is not area and not area.isAncestorOf(w.curves.af_length)


def test_svg_export_clips_every_plot(window, tmp_path):
    w = window
    w.curves.lmax.setValue(0.8)                  # PE1 rises far above the passive plot
    target = tmp_path / "c.svg"
    w.prompts.add(str(target))
    trigger(w, "action_export_curves")
    svg = target.read_text()
    assert QSvgRenderer(str(target)).isValid()
    for text in ("Export curves", "Af at L", "PE1 with Lmax =", "Draw:"):
        assert text not in svg
    assert "<image" not in svg                     # marks drawn as shapes, not pasted pixmaps
    clips = {}
    for cid, d in re.findall(r'<clipPath id="([^"]+)">\s*<path[^>]*d="([^"]+)"', svg):
        nums = [float(v) for v in re.findall(r"-?[\d.]+", d)]
        xs, ys = nums[0::2], nums[1::2]
        clips[cid] = (round(min(xs)), round(min(ys)), round(max(xs)), round(max(ys)))
    area = w.curves.plot_area
    views = plot_views(area)
    assert len(views) == 6                          # five plots and the legend
    rects = {}
    for v in views:
        o = v.mapTo(area, QPoint(0, 0))
        rects[v] = (o.x(), o.y(), o.x() + v.viewport().width(), o.y() + v.viewport().height())
    # every drawing is clipped, and inside one view
    groups = re.findall(r'<g clip-path="url\(#([^)]+)\)"><g ([^>]*)>', svg)
    assert len(groups) > 100

    def inside(c, r):
        return r[0] - 1 <= c[0] and r[1] - 1 <= c[1] and c[2] <= r[2] + 1 and c[3] <= r[3] + 1

    for cid, _attrs in groups:
        assert any(inside(clips[cid], r) for r in rects.values()), clips[cid]
    # PE1 and PE2 (#444444 in the passive plot) are cut at the plot's data area
    passive = rects[w.curves.plots["passive"]]
    pe = [clips[cid] for cid, attrs in groups if 'stroke="#444444"' in attrs and 'stroke-width="2"' in attrs]
    assert pe
    unclipped = re.findall(r'(?<!">)<g [^>]*stroke="#444444"[^>]*stroke-width="2"', svg)
    assert not unclipped
    vb = w.curves.plots["passive"].getPlotItem().getViewBox()
    data = vb.mapRectToScene(vb.boundingRect())
    for c in pe:
        if inside(c, passive):
            assert c[1] >= passive[1] + data.top() - 1 and c[3] <= passive[1] + data.bottom() + 1


def test_svg_lines_keep_their_width_in_every_viewer(window, tmp_path):
    """Lines drawn with cosmetic pens carry their coordinates, not a scaling
    matrix: viewers that ignore vector-effect (librsvg) would otherwise
    widen each stroke by the data-to-pixel factor."""
    w = window
    target = tmp_path / "c.svg"
    w.curves.export(target)
    svg = target.read_text()
    groups = re.findall(r'<g [^>]*transform="matrix\(([^)]*)\)"[^>]*>(.*?)</g>', svg, re.S)
    assert groups
    for matrix, body in groups:
        if "<text" in body or "<image" in body or not body.strip():
            continue
        a, _b, _c, d, _e, _f = (float(v) for v in matrix.split(","))
        assert (a, d) == (1, 1), (matrix, body[:200])


def test_portable_svg_maps_exponents_and_leaves_unknown_paths():
    from vm_gui.common.plotexport import _portable_svg
    text = ('<g fill="none" transform="matrix(100,0,0,-10,5,7)"\n>\n'
            '<path vector-effect="non-scaling-stroke" d="M0.5,3.963e-08 L1,2 "/>\n</g>')
    out = _portable_svg(text)
    assert "matrix" not in out and 'd="M55,7 L105,-13 "' in out
    arc = '<g transform="matrix(2,0,0,2,0,0)"\n>\n<path d="M0,0 A1,1 0 0 1 2,2 "/>\n</g>'
    assert _portable_svg(arc) == arc
