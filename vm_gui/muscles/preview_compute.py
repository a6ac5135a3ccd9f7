"""The preview's computation: runs in a worker thread, free of Qt.

Models come from ``vm_core.build_model`` and the test responses from
``vm_core.protocols``; this module only picks them and names the curves.
"""
from __future__ import annotations

import re

import numpy as np

from vm_core.muscles import RECRUITMENT

def _protocol_list():
    """(key, label, tooltip) of the core's protocols, in its order."""
    try:
        from vm_core import protocols
    except ImportError:
        return [("twitch", "Twitch", "")]
    out = []
    for key, label in protocols.PROTOCOLS.items():
        fn = getattr(protocols, key.replace("-", "_"), None)
        if fn is None:
            fn = {"sine-activation": getattr(protocols, "sine_activation", None)}.get(key)
        doc = (fn.__doc__ or "").strip().split("\n\n")[0].replace("\n", " ") if fn else ""
        doc = re.sub(r":func:`(\w+)`", r"\1", doc).replace("*", "")
        out.append((key, label, " ".join(doc.split())))
    return out


#: (key, label, tooltip) of the preview protocols, in menu order
PROTOCOLS = _protocol_list()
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


def _axis_label(text: str) -> tuple[str, str]:
    """'fascicle length (L0)' -> ('Fascicle length', 'L0')."""
    if "(" in text and text.endswith(")"):
        name, unit = text[:-1].split("(", 1)
        return name.strip().capitalize(), unit.strip()
    return text.capitalize(), ""


def compute(job: dict) -> dict:
    """Compute the preview curves of *job* (see PreviewPanel.make_job).

    Returns
    -------
    dict
        ``curves``: [{muscle, strategy, label, x, y}] (force in N against
        time, or for the sweeps the steady force in F0 against the swept
        variable); ``extra``: the additional outputs against time;
        ``notes``; ``xlabel``/``ylabel`` as (name, unit).
    """
    build, protocols = _protocols()
    db, key = job["db"], job["protocol"]
    multi_s = len(job["strategies"]) > 1
    curves, extra, notes = [], [], list(job.get("notes", []))
    xlabel, ylabel = ("Time", "s"), ("Force", "N")
    for name in job["names"]:
        for strat in job["strategies"]:
            model = build(db, name, recruitment=strat, outputs=job["outputs"])
            settings = job.get("settings")
            res = protocols.run_with_settings(model, key, settings) if settings is not None \
                else protocols.run(model, key)
            for w in list(model.spec.warnings) + list(res.warnings):
                if w not in notes:
                    notes.append(str(w))
            label = name + (f" — {RECRUITMENT[strat][0]}" if multi_s else "")
            if res.is_sweep:
                xlabel, ylabel = _axis_label(res.x_label), _axis_label(res.y_label)
                curves.append({"muscle": name, "strategy": strat, "label": label, "x": np.asarray(res.x),
                               "y": np.asarray(res.y)})
                if res.passive is not None:
                    extra.append({"muscle": name, "strategy": strat, "output": "passive (F0)",
                                  "label": f"{label}: passive (F0)",
                                  "x": np.asarray(res.x), "y": np.asarray(res.passive)})
                continue
            curves.append({"muscle": name, "strategy": strat, "label": label, "x": np.asarray(res.time),
                           "y": np.asarray(res.force)})
            for out in job["outputs"]:
                extra.append({"muscle": name, "strategy": strat, "output": OUTPUT_LABELS[out],
                              "label": f"{label}: {OUTPUT_LABELS[out]}",
                              "x": np.asarray(res.time), "y": np.asarray(getattr(res, out))})
    return {"curves": curves, "extra": extra, "notes": notes, "xlabel": xlabel, "ylabel": ylabel}
