"""The preview's settings: activation, musculotendon length, FES stimulus
rate, duration, and the manual's input advice (length smoothing, activation
exponent), remembered between sessions (QSettings).

The bar only collects numbers; what each protocol takes, the limits and the
length conversion are the core's (:class:`vm_core.protocols.ProtocolSettings`).
"""
from __future__ import annotations

from PySide6.QtCore import Signal
from PySide6.QtWidgets import QComboBox, QDoubleSpinBox, QHBoxLayout, QLabel, QWidget

from vm_core import protocols
from vm_gui.common.recent import settings as app_settings

APP_NAME = "vm-muscles"
GROUP = "preview"
#: length shown per unit the first time (fraction of Lpath, cm)
LENGTH_START = {"Lpath": 0.9, "cm": 10.0}


def _spin(name, lo, hi, step, decimals, suffix, tip, special=None):
    s = QDoubleSpinBox()
    s.setObjectName(name)
    s.setDecimals(decimals)
    s.setSingleStep(step)
    if special is not None:
        # the special text sits one step below the first valid value: stepping up from it is valid
        s.setRange(lo - step, hi)
        s.setSpecialValueText(special)
    else:
        s.setRange(lo, hi)
    s.setSuffix(suffix)
    s.setToolTip(tip)
    s.setKeyboardTracking(False)        # one recomputation per finished entry, not per digit
    s.setMaximumWidth(92)
    return s


class PreviewSettingsBar(QWidget):
    """Activation, length, FES rate and duration of the preview's protocol."""

    #: a setting changed (the preview recomputes)
    changed = Signal()

    def __init__(self, parent=None):
        super().__init__(parent)
        lo, hi, _u = protocols.SETTING_LIMITS["activation"]
        self.activation = _spin("preview_activation", lo, hi, 0.05, 2, "",
                                "Activation (0..1): the level of a tetanus, the peak of a ramp or of the "
                                "sine, the activation of the length ramps and sweeps")
        self.activation.setValue(1.0)
        self.length_unit = QComboBox()
        self.length_unit.setObjectName("preview_length_unit")
        for key, label in protocols.LENGTH_UNITS.items():
            self.length_unit.addItem(label, key or "")
        self.length_unit.setToolTip("Musculotendon length of the isometric protocols: optimal (the fascicle "
                                    "at L0), x Lpath (a fraction of the muscle's Lpath), or centimetres")
        self.length = _spin("preview_length", 0.01, 1000.0, 0.01, 3, "",
                            "Musculotendon length of the isometric protocols")
        _f0, fhi, fu = protocols.SETTING_LIMITS["frequency"]
        self.frequency = _spin("preview_frequency", 0.0, fhi, 5, 1, f" {fu}",
                               "Stimulus rate of Intramuscular FES (the natural strategies code their "
                               "firing rate from the activation)", special="default")
        dlo, dhi, du = protocols.SETTING_LIMITS["duration"]
        self.duration = _spin("preview_duration", dlo, dhi, 0.1, 2, f" {du}",
                              "Length of the trace (twitch, sine), or of the recording around a tetanus "
                              "(its stimulus ends 0.3 s before the end)", special="default")
        slo, shi, su = protocols.ADVICE_LIMITS["smooth_length"]
        self.smooth_length = _spin("preview_smooth_length", slo, shi, 1, 1, f" {su}",
                                   "Low-pass the musculotendon length at this cut-off before simulating (a "
                                   "zero-phase 2nd-order Butterworth, the manual's advice for kinematic data); "
                                   "for the protocols whose length moves", special="off")
        xlo, xhi, _xu = protocols.ADVICE_LIMITS["activation_exponent"]
        self.activation_exponent = _spin("preview_activation_exponent", xlo, xhi, 0.05, 2, "",
                                         "Replace the activation u by u^X before simulating (0 < X <= 1; the "
                                         "manual's Appendix C suggests 1/2, or 1/3 below 5 units per fiber type)",
                                         special="off")
        self._lengths = dict(LENGTH_START)
        self._loading = False

        lay = QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        self.labels = {}
        for key, text, widgets in (("activation", "Activation:", [self.activation]),
                                   ("length", "Length:", [self.length_unit, self.length]),
                                   ("frequency", "FES rate:", [self.frequency]),
                                   ("duration", "Duration:", [self.duration]),
                                   ("smooth_length", "Smoothing:", [self.smooth_length]),
                                   ("activation_exponent", "Exponent:", [self.activation_exponent])):
            lab = QLabel(text)
            lab.setToolTip(widgets[-1].toolTip())
            self.labels[key] = lab
            lay.addWidget(lab)
            for w in widgets:
                lay.addWidget(w)
            lay.addSpacing(4)
        lay.addStretch(1)
        self.load()
        for s in (self.activation, self.length, self.frequency, self.duration, self.smooth_length,
                  self.activation_exponent):
            s.valueChanged.connect(self._edited)
        self.length_unit.currentIndexChanged.connect(self._unit_changed)

    # ------------------------------------------------------------------ values
    def value(self) -> protocols.ProtocolSettings:
        """The settings as the core takes them."""
        unit = self.unit()

        def opt(spin):
            return None if spin.value() == spin.minimum() else spin.value()

        return protocols.ProtocolSettings(
            activation=self.activation.value(), length=self.length.value() if unit else None,
            length_unit=unit, frequency=opt(self.frequency), duration=opt(self.duration),
            smooth_length=opt(self.smooth_length), activation_exponent=opt(self.activation_exponent))

    def unit(self) -> str | None:
        """The length unit: "Lpath", "cm" or None (the optimal length)."""
        return self.length_unit.currentData() or None

    def set_value(self, **values) -> None:
        """Set some settings (activation=, length_unit=, length=, frequency=,
        duration=; None = the default) as a user would, one change signal."""
        self._loading = True
        try:
            if "length_unit" in values:
                self.length_unit.setCurrentIndex(self.length_unit.findData(values["length_unit"] or ""))
                self._show_unit()
            for key in ("activation", "length", "frequency", "duration", "smooth_length", "activation_exponent"):
                if key in values:
                    v, spin = values[key], getattr(self, key)
                    spin.setValue(spin.minimum() if v is None else v)
        finally:
            self._loading = False
        self._edited()

    def applicable(self, protocol: str, fes: bool) -> None:
        """Grey out what *protocol* does not take (the rate without FES)."""
        takes = protocols.SETTINGS.get(protocol, ())
        for key, widgets in (("activation", [self.activation]), ("length", [self.length_unit, self.length]),
                             ("frequency", [self.frequency]), ("duration", [self.duration]),
                             ("smooth_length", [self.smooth_length]),
                             ("activation_exponent", [self.activation_exponent])):
            on = key in takes and (key != "frequency" or fes)
            self.labels[key].setEnabled(on)
            for w in widgets:
                w.setEnabled(on and (w is not self.length or self.unit() is not None))

    # ------------------------------------------------------------------ memory
    def _unit_changed(self, _i) -> None:
        if self._loading:
            return
        self._show_unit()
        self._edited()

    def _show_unit(self) -> None:
        unit = self.unit()
        was = self._loading
        self._loading = True
        try:
            self.length.setEnabled(unit is not None)
            self.length.setVisible(unit is not None)     # the optimal length needs no number
            self.length.setSuffix(" cm" if unit == "cm" else "")
            if unit is not None:
                self.length.setValue(self._lengths[unit])
        finally:
            self._loading = was

    def _edited(self, *_):
        if self._loading:
            return
        unit = self.unit()
        if unit is not None:
            self._lengths[unit] = self.length.value()
        self.save()
        self.changed.emit()

    def save(self) -> None:
        s = app_settings(APP_NAME)
        s.beginGroup(GROUP)
        s.setValue("activation", self.activation.value())
        s.setValue("length_unit", self.unit() or "")
        s.setValue("length_Lpath", self._lengths["Lpath"])
        s.setValue("length_cm", self._lengths["cm"])
        s.setValue("frequency", self.frequency.value())
        s.setValue("duration", self.duration.value())
        s.setValue("smooth_length", self.smooth_length.value())
        s.setValue("activation_exponent", self.activation_exponent.value())
        s.endGroup()
        s.sync()

    def load(self) -> None:
        s = app_settings(APP_NAME)
        s.beginGroup(GROUP)

        def num(key, default):
            try:
                return float(s.value(key, default))
            except (TypeError, ValueError):
                return default

        self._loading = True
        try:
            self.activation.setValue(num("activation", 1.0))
            for unit in ("Lpath", "cm"):
                self._lengths[unit] = num(f"length_{unit}", LENGTH_START[unit])
            unit = s.value("length_unit", "") or ""
            self.length_unit.setCurrentIndex(max(0, self.length_unit.findData(unit)))
            self._show_unit()
            self.frequency.setValue(num("frequency", self.frequency.minimum()))
            self.duration.setValue(num("duration", self.duration.minimum()))
            self.smooth_length.setValue(num("smooth_length", self.smooth_length.minimum()))
            self.activation_exponent.setValue(num("activation_exponent", self.activation_exponent.minimum()))
        finally:
            self._loading = False
            s.endGroup()
