"""The manual distribution window: one muscle's motor units by fiber type.

The totals table shows each fiber type's fraction P, unit count N and
apportioning method; editing P (or N) re-apportions by the type's method.
The units table shows each unit's PCSA fraction; editing one makes the type
'manual' and its P the sum of its units (SPEC 2.2; the core does both).
Edits go through the main window's undo stack.
"""
from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QAbstractTableModel, QModelIndex, Qt
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import (QAbstractItemView, QDialog, QHBoxLayout, QLabel, QPushButton, QSplitter,
                               QTableView, QVBoxLayout)

from vm_core import commands as C
from vm_core.muscles import RECRUITMENT
from vm_gui.common.fieldlabels import FieldLabels

from .preview import PALETTE

TOTAL_COLUMNS = [("fraction", "Total PCSA (P)", "Fraction of the muscle's PCSA given to this fiber type; "
                  "editing it re-apportions the units by the type's method"),
                 ("n_units", "Units (N)", "Number of motor units; editing it re-apportions"),
                 ("method", "Method", "Apportioning method (Muscles → Apportion to change it); read-only")]
#: row header of the units table
UNIT_ROW = "Unit {k}"


def field_labels(fallback: FieldLabels | None = None) -> FieldLabels:
    """The names this window shows for the core's fields: the totals table's
    columns (TOTAL_COLUMNS) by fiber type (its rows), and the units table's
    cells (row 'Unit k', column the fiber type)."""
    total = {k: h for k, h, _t in TOTAL_COLUMNS}
    return FieldLabels(patterns={"PCSA/units of {ft}": total["fraction"] + " of {ft}",
                                 "PCSA fraction of {ft}": total["fraction"] + " of {ft}",
                                 "units of {ft}": total["n_units"] + " of {ft}",
                                 "unit {k} of {ft}": UNIT_ROW + " of {ft}"}, fallback=fallback)


class _Base(QAbstractTableModel):
    def __init__(self, dialog):
        super().__init__(dialog)
        self.dialog = dialog
        self.invalid = {}

    @property
    def muscle(self):
        return self.dialog.muscle

    @property
    def fts(self):
        return self.dialog.fiber_types()

    def reset(self):
        """Show the muscle again: a reset only when the shape changed (a reset
        during a commit would close the editor being committed)."""
        shape = (self.rowCount(), self.columnCount())
        if shape != getattr(self, "_shape", None):
            self.beginResetModel()
            self._shape = shape
            self.endResetModel()
        elif shape[0] and shape[1]:
            self.dataChanged.emit(self.index(0, 0), self.index(shape[0] - 1, shape[1] - 1))
            self.headerDataChanged.emit(Qt.Horizontal, 0, shape[1] - 1)
            self.headerDataChanged.emit(Qt.Vertical, 0, shape[0] - 1)


class TotalsModel(_Base):
    """Rows: fiber types; columns: P, N, method."""

    def rowCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self.fts)

    def columnCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(TOTAL_COLUMNS)

    def headerData(self, s, o, role=Qt.DisplayRole):
        if o == Qt.Horizontal and s < len(TOTAL_COLUMNS):
            if role == Qt.DisplayRole:
                return TOTAL_COLUMNS[s][1]
            if role == Qt.ToolTipRole:
                return TOTAL_COLUMNS[s][2]
        if o == Qt.Vertical and role == Qt.DisplayRole and s < len(self.fts):
            return self.fts[s]
        return None

    def data(self, index, role=Qt.DisplayRole):
        if not index.isValid():
            return None
        ft = self.fts[index.row()]
        a = self.muscle.allocation(ft)
        key = TOTAL_COLUMNS[index.column()][0]
        if role in (Qt.DisplayRole, Qt.EditRole):
            return {"fraction": f"{a.fraction:.6g}", "n_units": str(a.n_units), "method": a.method_string}[key]
        if role == Qt.BackgroundRole and (index.row(), key) in self.invalid:
            return QBrush(QColor(255, 200, 200))
        if role == Qt.ToolTipRole and (index.row(), key) in self.invalid:
            return "Refused: " + self.invalid[(index.row(), key)]
        return None

    def flags(self, index):
        f = Qt.ItemIsEnabled | Qt.ItemIsSelectable
        if TOTAL_COLUMNS[index.column()][0] != "method":
            f |= Qt.ItemIsEditable
        return f

    def setData(self, index, value, role=Qt.EditRole):
        if role != Qt.EditRole:
            return False
        ft = self.fts[index.row()]
        key = TOTAL_COLUMNS[index.column()][0]
        a = self.muscle.allocation(ft)
        d = self.dialog
        if str(value).strip() == self.data(index):
            return False
        if key == "fraction":
            cmd = C.SetAllocation(d.mdb, d.row, ft, str(value), None)
        else:
            cmd = C.SetAllocation(d.mdb, d.row, ft, a.fraction, str(value).strip())
        return d.apply(cmd, self, (index.row(), key))


class UnitsModel(_Base):
    """Rows: unit number; columns: fiber types."""

    def rowCount(self, parent=QModelIndex()):
        if parent.isValid():
            return 0
        return max([self.muscle.allocation(ft).n_units for ft in self.fts] + [0])

    def columnCount(self, parent=QModelIndex()):
        return 0 if parent.isValid() else len(self.fts)

    def headerData(self, s, o, role=Qt.DisplayRole):
        if role != Qt.DisplayRole:
            return None
        if o == Qt.Horizontal:
            return self.fts[s] if s < len(self.fts) else None
        return UNIT_ROW.format(k=s + 1)

    def data(self, index, role=Qt.DisplayRole):
        if not index.isValid():
            return None
        ft = self.fts[index.column()]
        a = self.muscle.allocation(ft)
        k = index.row()
        if role in (Qt.DisplayRole, Qt.EditRole):
            return f"{a.units[k]:.6g}" if k < len(a.units) else ""
        if role == Qt.BackgroundRole:
            if (k, ft) in self.invalid:
                return QBrush(QColor(255, 200, 200))
            if k >= a.n_units:
                return QBrush(QColor(235, 235, 235))
        if role == Qt.ToolTipRole:
            if (k, ft) in self.invalid:
                return "Refused: " + self.invalid[(k, ft)]
            if k < a.n_units:
                return f"PCSA of unit {k + 1} of {ft}, as a fraction of the whole muscle's PCSA"
        return None

    def flags(self, index):
        f = Qt.ItemIsEnabled | Qt.ItemIsSelectable
        ft = self.fts[index.column()]
        if index.row() < self.muscle.allocation(ft).n_units:
            f |= Qt.ItemIsEditable
        return f

    def setData(self, index, value, role=Qt.EditRole):
        if role != Qt.EditRole:
            return False
        ft = self.fts[index.column()]
        if str(value) == self.data(index):
            return False
        d = self.dialog
        return d.apply(C.SetUnit(d.mdb, d.row, ft, index.row(), str(value)), self, (index.row(), ft))


class ManualDistributionDialog(QDialog):
    """Edit the unit PCSAs of one muscle of ``window.mdb`` (given by its row
    when opened; then followed as that muscle, wherever it moves; the window
    closes when the muscle is deleted)."""

    def __init__(self, window, row: int):
        super().__init__(window)
        self.window = window
        self.muscle_obj = window.mdb.muscles[row]
        self.field_labels = field_labels(window.field_labels)
        self.setModal(False)
        self.setAttribute(Qt.WA_DeleteOnClose, True)
        self.resize(900, 620)
        lay = QVBoxLayout(self)
        self.heading = QLabel()
        lay.addWidget(self.heading)
        self.totals = TotalsModel(self)
        self.units = UnitsModel(self)
        self.totals_view = QTableView()
        self.totals_view.setModel(self.totals)
        self.units_view = QTableView()
        self.units_view.setModel(self.units)
        for v in (self.totals_view, self.units_view):
            v.setEditTriggers(QAbstractItemView.DoubleClicked | QAbstractItemView.EditKeyPressed
                              | QAbstractItemView.AnyKeyPressed | QAbstractItemView.SelectedClicked)
            v.horizontalHeader().setDefaultSectionSize(110)
        self.plot = pg.PlotWidget()
        self.plot.setLabel("left", "Unit PCSA (fraction of muscle)")
        self.plot.setLabel("bottom", "Motor unit, in recruitment order")
        self.plot.showGrid(y=True, alpha=0.25)
        self.legend = self.plot.addLegend(offset=(10, 2), colCount=4)
        self.plot.getPlotItem().getAxis("left").enableAutoSIPrefix(False)
        self.thr_view = pg.ViewBox()
        self.plot.getPlotItem().showAxis("right")
        self.plot.getPlotItem().scene().addItem(self.thr_view)
        self.plot.getPlotItem().getAxis("right").linkToView(self.thr_view)
        self.plot.getPlotItem().getAxis("right").setLabel("Threshold (activation)")
        self.thr_view.setXLink(self.plot.getPlotItem())
        self.plot.getPlotItem().vb.sigResized.connect(
            lambda: self.thr_view.setGeometry(self.plot.getPlotItem().vb.sceneBoundingRect()))
        split = QSplitter(Qt.Vertical)
        split.addWidget(self.totals_view)
        split.addWidget(self.units_view)
        split.addWidget(self.plot)
        split.setSizes([130, 220, 260])
        lay.addWidget(split, 1)
        self.note = QLabel()
        self.note.setWordWrap(True)
        lay.addWidget(self.note)
        buttons = QHBoxLayout()
        self.undo_button = QPushButton("Undo")
        self.undo_button.clicked.connect(window.act_undo.trigger)
        self.redo_button = QPushButton("Redo")
        self.redo_button.clicked.connect(window.act_redo.trigger)
        close = QPushButton("Close")
        close.clicked.connect(self.close)
        buttons.addWidget(self.undo_button)
        buttons.addWidget(self.redo_button)
        buttons.addStretch(1)
        buttons.addWidget(close)
        lay.addLayout(buttons)
        window.share_actions(self)
        window.document.subscribe(self._document_changed)
        window.undo_stack.indexChanged.connect(self._stack_moved)
        self.refresh()
        self._stack_moved()

    @property
    def mdb(self):
        return self.window.mdb

    @property
    def row(self) -> int | None:
        """The muscle's row now (None when it was deleted)."""
        return self.window.document.index_of(self.muscle_obj)

    @property
    def muscle(self):
        return self.muscle_obj

    def _document_changed(self, changes):
        if self.row is None:     # deleted, or another database opened
            self.close()
            return
        if any(c.obj is self.muscle_obj or c.kind in ("database", "reset") or c.collection == "fiber_types"
               for c in changes):
            self.refresh()
        else:
            self.setWindowTitle(self._title())

    def _stack_moved(self, *_):
        try:
            s = self.window.undo_stack
            s.count()
        except RuntimeError:          # the main window is being deleted
            return
        for b, can, text, verb in ((self.undo_button, s.canUndo(), s.undoText(), "Undo"),
                                   (self.redo_button, s.canRedo(), s.redoText(), "Redo")):
            b.setEnabled(can)
            b.setToolTip(f"{verb} {text}" if can else f"Nothing to {verb.lower()}")

    def _title(self) -> str:
        m = self.muscle_obj
        return f"Unit PCSAs of {m.name or '(unnamed)'} (row {(self.row or 0) + 1}) — Virtual Muscle Muscles"

    def closeEvent(self, event):
        self.window.document.unsubscribe(self._document_changed)
        self.window.forget_window(self)
        try:
            self.window.undo_stack.indexChanged.disconnect(self._stack_moved)
        except (RuntimeError, TypeError):
            pass
        super().closeEvent(event)

    def fiber_types(self) -> list[str]:
        return self.mdb.columns()

    def apply(self, cmd, model, cell) -> bool:
        err = self.window.run(cmd, self.field_labels)
        if err is not None:
            model.invalid[cell] = err
            self.note.setText("Refused: " + err)
            model.layoutChanged.emit()
            return False
        model.invalid.pop(cell, None)
        return True

    def refresh(self):
        if self.row is None:
            self.close()
            return
        m = self.muscle
        self.setWindowTitle(self._title())
        self.heading.setText(f"<b>{m.name or '(unnamed muscle)'}</b>: motor units by fiber type "
                             "(fractions of the whole muscle's PCSA)")
        self.totals.reset()
        self.units.reset()
        self._draw()

    def bars(self):
        """(fiber type, unit PCSA) of every unit in recruitment order, and the
        recruitment thresholds of the database's natural strategy: one per unit
        (Natural Discrete) or one per fiber type (Natural Continuous); None
        for Intramuscular FES or a muscle that cannot become a model yet.
        The order and the thresholds come from the core's model builder."""
        from vm_core.model import from_database
        m = self.muscle
        strat = self.mdb.recruitment
        try:
            spec = from_database(self.mdb, m.name, recruitment="natural-discrete")
            names = [t["name"] for t in spec.types]
            order = [(names[t], p) for t, p in zip(spec.unit_type, spec.unit_pcsa)]
        except Exception as e:  # unnamed or invalid muscle: show the units as listed
            self.note.setText(f"Thresholds not shown: {e}")
            order = [(ft, u) for ft in self.fiber_types() for u in m.allocation(ft).units]
            return order, None
        self.note.setText("")
        if strat in ("natural-discrete-bc", "natural-discrete"):
            return order, list(spec.unit_threshold)
        if strat == "natural-continuous":
            lumped = from_database(self.mdb, m.name, recruitment=strat)
            by_type = dict(zip([t["name"] for t in lumped.types], lumped.unit_threshold))
            return order, [by_type[ft] for ft, _u in order]
        self.note.setText("Intramuscular FES lumps each fiber type into one unit whatever its number of units: "
                          "the unit sizes below matter only for the natural strategies.")
        return order, None

    def _draw(self):
        self.plot.clear()
        self.legend.clear()
        self.thr_view.clear()
        order, thr = self.bars()
        fts = list(dict.fromkeys(ft for ft, _u in order))
        for j, ft in enumerate(fts):
            xs = [k + 1 for k, (f, _u) in enumerate(order) if f == ft]
            ys = [u for f, u in order if f == ft]
            col = PALETTE[j % len(PALETTE)]
            self.plot.addItem(pg.BarGraphItem(x=xs, height=ys, width=0.7, brush=pg.mkBrush(*col, 180),
                                              name=ft))
        if thr is not None:
            sc = pg.ScatterPlotItem(x=np.arange(1, len(thr) + 1), y=thr, symbol="o", size=8,
                                    brush=pg.mkBrush(0, 0, 0), pen=pg.mkPen(None))
            self.thr_view.addItem(sc)
            self.thr_view.setYRange(0, 1.05, padding=0)
            what = "type threshold" if self.mdb.recruitment == "natural-continuous" else "threshold"
            self.legend.addItem(sc, f"{what} ({RECRUITMENT[self.mdb.recruitment][0]})")
        self.plot.getPlotItem().getAxis("right").setStyle(showValues=thr is not None)
        # motor units are counted: whole-number ticks, about a dozen at most
        step = max(1, -(-len(order) // 12))
        self.plot.getPlotItem().getAxis("bottom").setTickSpacing(step, step)
