"""Help texts of the muscle app, after the Virtual Muscle 4.0 manual, in our words."""
from __future__ import annotations

from vm_core.muscles import RECRUITMENT

PROPERTIES = """\
<h3>Muscle properties</h3>
<dl>
<dt><b>Muscle name</b></dt><dd>A unique name for each muscle. A row without a name is not saved
and cannot be exported.</dd>
<dt><b>Mass (g)</b></dt><dd>Wet mass of the muscle belly. With the muscle density, fixed at
1.06 g/cm³, it gives the muscle volume and so its PCSA; half of it also acts as the stabilising
mass between fascicles and tendon.</dd>
<dt><b>Fascicle L0 (cm)</b></dt><dd>Mean fascicle length at which the muscle produces its maximal
isometric tetanic force (usually 10&ndash;30 % shorter than the length of peak twitch force).</dd>
<dt><b>Tendon L0T (cm)</b></dt><dd>Length of all series connective tissue (external tendon and
aponeurosis) when it carries F0. Must be greater than zero; an empty entry becomes 0.1 cm.</dd>
<dt><b>Lpath (cm)</b></dt><dd>Longest whole musculotendon path length reached at the most extreme
posture. It sets Lmax, which scales the passive tension.</dd>
<dt><b>Ur</b></dt><dd>Activation at which the last motor unit is recruited (Natural strategies):
above Ur, force rises only by frequency modulation up to fmax at activation 1. 0.8 is a reasonable
default; lower values suit muscles of very uniform fiber type.</dd>
<dt><b>PCSA (cm²)</b>, read-only</dt><dd>Physiological cross-sectional area: mass / (1.06 × L0).</dd>
<dt><b>F0 (N)</b>, read-only</dt><dd>Maximal isometric force: PCSA × the specific tension, which
version 4 keeps in the fiber-type database (Muscles &rarr; Fiber-type database parameters).</dd>
<dt><b>Lmax (L0)</b>, read-only</dt><dd>Fascicle length at Lpath, in units of L0, with the tendon
stretched only by the passive force there. Reasonable values lie between 1 and about 1.3.</dd>
<dt><b>Fiber-type columns (P/N)</b></dt><dd>Fraction of the muscle's PCSA given to the fiber type
and its number of motor units, typed as e.g. <tt>0.5/2</tt>. The fractions of a muscle should add
up to 1; when they do not, saving offers to rescale them, to save as they are, or to cancel.
A fiber type with units must have a fraction; 0/0 means the type is not used.</dd>
</dl>
"""

APPORTIONING = """\
<h3>Sizes of motor units (apportioning)</h3>
<p>Units of one fiber type are recruited in the order listed, so list them from small to large.
Each fiber type of each muscle remembers how its PCSA is divided among its units:</p>
<ul>
<li><b>default</b>: unit n gets P (R + n) / ((R + 1) + ... + (R + N)), with R the fiber type's
recruitment rank; later units are larger, and types of high rank vary less in size.</li>
<li><b>geometric</b>: each unit is (1 + g) times the one before; you give the fractional increase g
(0.2 means 20 % larger).</li>
<li><b>equal</b>: every unit gets P / N.</li>
<li><b>manual</b>: you type each unit's PCSA in <i>Muscles &rarr; Manually distribute unit
PCSAs</i>. Editing a unit makes the type manual and its total the sum of its units; editing the
total re-apportions by the type's method.</li>
</ul>
"""

STRATEGIES = {
    "natural-discrete-bc": (
        "Inputs: activation U (0 to 1) and musculotendon length. Size-ordered recruitment: every unit "
        "of a lower-ranked fiber type is recruited before any unit of the next one; within a type, "
        "units follow their listed order. Unit j starts at the threshold Ur times the cumulative PCSA up "
        "to it, firing at fmin, and reaches fmax at U = 1. Includes the activation delay modelled by an "
        "effective fascicle length (the original block-diagram model)."),
    "natural-discrete": (
        "Inputs: activation U and length. The same recruitment as Natural Discrete (Brown & Cheng), "
        "without the effective-length delay: the activation-frequency relation uses the current fascicle "
        "length, which avoids an internal feedback loop that can destabilise limb simulations."),
    "natural-continuous": (
        "Inputs: activation U and length. One lumped unit per fiber type, frequency-modulated and "
        "weighted to approximate size-ordered recruitment; an effective activation follows U with rise "
        "and fall time constants of 0.03 s and 0.15 s. Much faster to compute; at partial activation it "
        "is not equal to Natural Discrete."),
    "intramuscular-fes": (
        "Inputs: activation U (the fraction of PCSA recruited by the stimulus), stimulus frequency "
        "(pps) and length. One lumped unit per fiber type whatever the number of units: all types are "
        "recruited in equal proportion, without regard to rank, and fire at the stimulus frequency."),
}


def strategies_html() -> str:
    parts = ["<h3>Recruitment strategies</h3>"]
    for key, (label, _orig) in RECRUITMENT.items():
        parts.append(f"<p><b>{label}</b> <tt>({key})</tt><br>{STRATEGIES[key]}</p>")
    parts.append("<p><b>Additional outputs</b>: besides the force (N), a model can output the "
                 "activation, the force in F0, the fascicle length (L0) and the fascicle velocity "
                 "(L0/s).</p>")
    return "".join(parts)


ABOUT = """\
<h3>Virtual Muscle for Python &mdash; Muscles</h3>
<p>Builds muscle databases from a fiber-type database, previews their force responses and exports
runnable muscle models. A rebuild of BuildMuscles from Virtual Muscle 4.0.1 (Loeb laboratory,
Song, Cheng, Brown and Loeb).</p>
<p>Version {version}.</p>
"""


def _version() -> str:
    import vm_core
    return vm_core.__version__


def equations_html() -> str:
    try:
        from vm_gui.common.help_equations import equations_html as eq
    except ImportError:  # pragma: no cover
        return "<p>See Appendices B to F of the Virtual Muscle manual.</p>"
    return eq()


#: help key -> (window title, html or callable giving html)
TOPICS = {
    "properties": ("Muscle properties", PROPERTIES),
    "apportioning": ("Apportioning methods", APPORTIONING),
    "strategies": ("Recruitment strategies", strategies_html),
    "equations": ("Model equations", equations_html),
    "about": ("About vm-muscles", lambda: ABOUT.format(version=_version())),
}
