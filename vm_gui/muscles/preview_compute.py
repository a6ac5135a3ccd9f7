"""The preview's computation: runs in a worker thread, free of Qt.

Models come from ``vm_core.build_model`` and the test responses from
``vm_core.protocols``; this module only picks them and names the curves.
"""
from __future__ import annotations

import numpy as np

from vm_core.muscles import OUTPUTS, RECRUITMENT

#: (key, label, tooltip) of the preview protocols, in menu order
PROTOCOLS = [
    ("twitch", "Twitch", "A brief full activation at L0: the twitch force"),
    ("tetanus", "Tetanus", "Full activation held, then released, at L0"),
    ("activation_ramp", "Activation ramp", "Activation rising slowly from 0 to 1 at L0: recruitment"),
    ("sinusoidal_activation", "Sinusoidal activation", "Activation 0 to 1 at 1 Hz, isometric"),
    ("length_ramps", "Length ramps", "Stretch and shortening ramps at constant activation"),
    ("force_length", "Force-length sweep", "Steady isometric force at full activation versus length"),
]
PROTOCOL_KEYS = [k for k, _l, _t in PROTOCOLS]

OUTPUT_LABELS = {"activation": "activation", "force_f0": "force (F0)",
                 "fascicle_length": "fascicle length (L0)", "fascicle_velocity": "fascicle velocity (L0/s)"}


class SimulatorUnavailable(RuntimeError):
    pass


def _protocols():
    try:
        import vm_core
        from vm_core import protocols
        build = vm_core.build_model
    except (ImportError, AttributeError) as e:
        raise SimulatorUnavailable(f"the simulator is not available yet ({e})") from None
    return build, protocols


def _get(res, name):
    if isinstance(res, dict):
        return res.get(name)
    return getattr(res, name, None)


def run_protocol(protocols, key: str, model):
    """Run protocol *key* on *model*; returns the core's result."""
    fn = getattr(protocols, key, None)
    if fn is None and hasattr(protocols, "run"):
        return protocols.run(key, model)
    if fn is None:
        raise SimulatorUnavailable(f"vm_core.protocols has no {key!r}")
    return fn(model)


def _xy(res, key):
    """(x, xlabel, force) of a protocol result."""
    for xname, label in (("time", ("Time", "s")), ("length", ("Musculotendon length", "m")),
                         ("fascicle_length", ("Fascicle length", "L0"))):
        x = _get(res, xname)
        if x is not None and (xname == "time" or key == "force_length"):
            return np.asarray(x, float), label
    raise ValueError(f"protocol {key!r} returned no time or length axis")


def compute(job: dict) -> dict:
    """Compute the preview curves of *job* (see PreviewPanel.make_job).

    Returns
    -------
    dict
        ``curves``: [{muscle, strategy, label, x, y}] force in N;
        ``extra``: the same for the additional outputs; ``notes``; ``xlabel``.
    """
    build, protocols = _protocols()
    db, key = job["db"], job["protocol"]
    multi_s = len(job["strategies"]) > 1
    curves, extra, notes = [], [], []
    xlabel = ("Time", "s")
    for name in job["names"]:
        for strat in job["strategies"]:
            model = build(db, name, recruitment=strat, outputs=job["outputs"])
            for w in getattr(model, "warnings", None) or getattr(getattr(model, "spec", None), "warnings", []) or []:
                if w not in notes:
                    notes.append(str(w))
            res = run_protocol(protocols, key, model)
            x, xlabel = _xy(res, key)
            label = name + (f" — {RECRUITMENT[strat][0]}" if multi_s else "")
            curves.append({"muscle": name, "strategy": strat, "label": label, "x": x,
                           "y": np.asarray(_get(res, "force"), float)})
            for out in job["outputs"]:
                y = _get(res, out)
                if y is not None:
                    extra.append({"muscle": name, "strategy": strat, "label": f"{label}: {OUTPUT_LABELS[out]}",
                                  "x": x, "y": np.asarray(y, float)})
    ylabel = ("Force", "N")
    return {"curves": curves, "extra": extra, "notes": notes, "xlabel": xlabel, "ylabel": ylabel}
