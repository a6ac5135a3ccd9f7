"""Help texts of the fiber-type editor's windows, after the original manual.

Definitions are in our words; the field names, units and defaults are the
core's tables (:mod:`vm_core.fibertypes`).
"""
from __future__ import annotations

from html import escape

from vm_core.fibertypes import COEFFICIENT_GROUPS, FIELD_UNITS, GENERAL_DEFAULTS, GENERAL_UNITS

MAIN_FIELDS = ["name", "recruitment_rank", "v05", "f05", "fmin", "fmax", "comments"]

MAIN_HELP = {
    "sarcomere_length": "Optimal sarcomere length of every fiber type in the database (um). "
                        "Typical values: frog 2.2, cat 2.4, human 2.7. Changing it asks whether to "
                        "rescale the active force-length curves (FL_omega of every fiber type) and the "
                        "passive PE2 curve, assuming the thick filament length stays constant.",
    "name": "Each fiber type needs a unique name; the muscle editor finds fiber types by an exact "
            "(case- and space-sensitive) match. A column whose name is left blank is not saved.",
    "recruitment_rank": "Order of recruitment within a muscle: fiber types of lower rank are recruited "
                        "first, and a higher rank only after all lower ranks. Any real number works; "
                        "its value also enters the default apportioning of PCSA among motor units, so "
                        "small integers work best (e.g. S = 1, FR = 2, FF = 4).",
    "v05": "V0.5 (L0/s): the shortening velocity that halves force in a maximal tetanic contraction. "
           "It is derived from the force-velocity coefficients; changing it rescales Vmax and bV (and "
           "the energy constants ch0, ch3) in proportion, and asks whether to scale f0.5 and the rise "
           "and fall times too (default no). A positive entry is read as shortening (5 means -5).",
    "f05": "f0.5 (pps): the firing rate giving half of maximal isometric tetanic force at L0. Changing "
           "it asks whether to rescale the rise and fall times Tf1..Tf4 (default yes) and then whether "
           "to scale V0.5 in proportion as well (default no). Must be > 0.",
    "fmin": "Fmin (in units of f0.5): firing rate of a motor unit when it is first recruited. "
            "Default 0.5. Must satisfy 0 <= Fmin < Fmax.",
    "fmax": "Fmax (in units of f0.5): firing rate at full activation of the muscle. Default 2.",
    "comments": "Free text about the fiber type (several lines allowed). Enter starts a new line; "
                "Tab or a click elsewhere commits.",
}

COEFFICIENT_HELP = {
    "FL_omega": "Width of the force-length curve FL(L) = exp(-|(L^beta - 1)/omega|^rho).",
    "FL_beta": "Skewness of the force-length curve.",
    "FL_rho": "Roundness of the force-length curve.",
    "Vmax": "Maximal shortening velocity (L0/s, negative): the concentric FV curve reaches 0 there.",
    "cV0": "Curvature of the concentric force-velocity curve.",
    "cV1": "Length dependence of the concentric curvature.",
    "aV0": "Lengthening (eccentric) force-velocity coefficient.",
    "aV1": "Length term of the eccentric coefficient.",
    "aV2": "Length-squared term of the eccentric coefficient.",
    "bV": "Curvature of the eccentric force-velocity curve (L0/s).",
    "af": "Scale of the activation-frequency relation (in units of f0.5).",
    "nf0": "Exponent of the activation-frequency relation at L0.",
    "nf1": "Length dependence of the exponent: nf = nf0 + nf1 (1/L - 1).",
    "TL": "Time constant of the effective length (ms), used only by the Brown & Cheng model.",
    "Tf1": "Rise time, length term (ms): Tf = Tf1 L^2 + Tf2 f_env while activation rises.",
    "Tf2": "Rise time, frequency term (ms).",
    "Tf3": "Fall time (ms): Tf = (Tf3 + Tf4 Af) / L while activation falls.",
    "Tf4": "Fall time, activation term (ms).",
    "aS1": "Sag level at low firing rates (no sag when aS1 = aS2).",
    "aS2": "Sag level at high firing rates.",
    "TS": "Sag time constant (ms).",
    "cY": "Amount of yield (0 = no yield).",
    "VY": "Velocity scale of yield (L0/s).",
    "TY": "Time constant of yield (ms).",
    "ch0": "Energy-rate constant: stored and kept in files, not used by the model.",
    "ch1": "Energy-rate constant: stored and kept in files, not used by the model.",
    "ch2": "Energy-rate constant: stored and kept in files, not used by the model.",
    "ch3": "Energy-rate constant: stored and kept in files, not used by the model.",
}

GENERAL_HELP = {
    "specific_tension": "Force per unit of physiological cross-sectional area (N/cm^2): F0 = PCSA x "
                        "specific tension.",
    "viscosity": "Viscosity eta of the parallel element (F0 per L0/s), added to PE1 for stability.",
    "c1": "Scale of the parallel elastic element PE1 = c1 k1 ln(exp((L/Lmax - Lr1)/k1) + 1).",
    "k1": "Curvature of PE1 (> 0).",
    "Lr1": "Rest length of PE1, in units of the muscle's Lmax.",
    "c2": "Scale of the thick-filament compression PE2 = min(0, c2 (exp(k2 (L - Lr2)) - 1)).",
    "k2": "Curvature of PE2 (scaled with the optimal sarcomere length).",
    "Lr2": "Rest length of PE2 in L0 (scaled with the optimal sarcomere length).",
    "cT": "Scale of the tendon curve Fse = cT kT ln(exp((Lse - LrT)/kT) + 1) (> 0).",
    "kT": "Curvature of the tendon curve (> 0).",
    "LrT": "Rest length of the tendon, in units of L0T (its length at F0).",
    "comments": "Free text about the whole database.",
}


def _unit(u: str) -> str:
    return f" ({escape(u)})" if u else ""


def main_help_html() -> str:
    from vm_core.fibertypes import FIELD_LABELS
    items = [("Optimal sarcomere length (um)", MAIN_HELP["sarcomere_length"])]
    items += [(FIELD_LABELS[a] + _unit(FIELD_UNITS.get(a, "")), MAIN_HELP[a]) for a in MAIN_FIELDS]
    items.append(("Clipboard contains",
                  "The fiber type last copied, cut or imported; Edit > Paste puts it over a column or "
                  "as a new column. Copy, cut and paste carry every coefficient, including those of the "
                  "Edit Coefficients window."))
    items.append(("Curves",
                  "The force-length, force-velocity (at L0), activation-frequency (at the chosen length), "
                  "passive and tendon curves of the selected fiber types (all of them when no column is "
                  "selected). V0.5 and f0.5 are marked on their curves."))
    return _dl("Fiber types: main window", items,
               "Fiber types are columns; scroll to reach them all. Every edit can be undone.")


def coefficients_help_html() -> str:
    items = []
    for group, attrs in COEFFICIENT_GROUPS:
        for a in attrs:
            items.append((f"{group}: {a}" + _unit(FIELD_UNITS.get(a, "")), COEFFICIENT_HELP[a]))
    return _dl("Fiber coefficients", items,
               "The hidden layer of coefficients of one fiber type, grouped by the curve they shape. "
               "Use Previous / Next to move between fiber types. Time constants are in ms.")


def general_help_html() -> str:
    items = []
    for a, text in GENERAL_HELP.items():
        if a == "comments":
            items.append(("Comments", text))
            continue
        items.append((f"{a}{_unit(GENERAL_UNITS.get(a, ''))}, default {GENERAL_DEFAULTS[a]:g}", text))
    return _dl("General parameters", items,
               "Properties shared by every fiber type of the database.")


def _dl(title: str, items, intro: str) -> str:
    body = "".join(f"<dt><b>{escape(t)}</b></dt><dd>{escape(d)}</dd>" for t, d in items)
    return f"<html><body><h2>{escape(title)}</h2><p>{escape(intro)}</p><dl>{body}</dl></body></html>"


ABOUT = ("<b>Virtual Muscle for Python: fiber types</b><br>"
         "Builds and edits fiber-type databases (.json, or the original .mat), as the "
         "BuildFiberTypes function of Virtual Muscle 4.0.1 (Loeb lab) did.<br>"
         "Model: Brown, Cheng &amp; Loeb (1999); Brown &amp; Loeb (2000); Cheng, Brown &amp; Loeb (2000).")
