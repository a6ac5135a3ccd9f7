"""Regenerate resources/databases/ from the original fixtures (developer tool).

Usage: python tools/make_shipped_databases.py ../shared/reference
"""
import sys
from pathlib import Path

import vm_core
from vm_core.muscles import Muscle, MuscleDatabase

ref = Path(sys.argv[1] if len(sys.argv) > 1 else "../shared/reference")
out = Path(__file__).resolve().parent.parent / "resources" / "databases"
for n in ("feline", "human"):
    vm_core.load(ref / f"{n}_fiber_types.mat").save(out / f"{n}_fiber_types.json")

human = vm_core.load(out / "human_fiber_types.json")
mdb = MuscleDatabase(human, fiber_type_path="human_fiber_types.json")
mdb.recruitment = "natural-discrete"
mdb.comments = ("Sample muscles on the human fiber types: the manual's Brachialis example, a two-headed "
                "biceps, Song et al.'s Appendix E muscle and muscles using each apportioning method.")
# name, mass g, L0 cm, L0T cm, Lpath cm, Ur, [(fiber type, P, N, method, g)]
rows = [
    ("Brachialis", 140, 9.0, 5.5, 17.0, 0.8, [("S", 0.5, 2, "default", 0), ("F", 0.5, 3, "default", 0)]),
    ("Biceps long head", 82, 13.6, 22.9, 38.2, 0.8, [("S", 0.4, 10, "geometric", 0.1), ("F", 0.6, 10, "geometric", 0.1)]),
    ("Biceps short head", 70, 15.0, 19.0, 36.2, 0.8, [("S", 0.4, 10, "equal", 0), ("F", 0.6, 10, "equal", 0)]),
    ("Soleus", 300, 4.4, 27.0, 31.3, 0.75, [("SS", 0.4, 10, "default", 0), ("S", 0.4, 10, "default", 0), ("F", 0.2, 5, "default", 0)]),
    ("Song App E", 122.4, 13.8, 4.2, 18.4, 0.8, [("S", 0.6, 30, "default", 0), ("F", 0.4, 30, "default", 0)]),
    ("Gastrocnemius medial", 250, 5.5, 35.0, 40.4, 0.8, [("S", 0.5, 20, "geometric", 0.05), ("F", 0.5, 20, "geometric", 0.1)]),
    ("Flexor digitorum (manual)", 30, 6.0, 8.0, 15.5, 0.85, [("S", 0.4, 3, "manual", [0.1, 0.12, 0.18]), ("F", 0.6, 3, "manual", [0.15, 0.2, 0.25])]),
]
for name, mass, L0, L0T, Lpath, Ur, alloc in rows:
    i = mdb.add_muscle(Muscle(name, mass, L0, L0T, Lpath, Ur))
    for ft, P, N, method, g in alloc:
        mdb.set_fraction_units(i, ft, P, N)
        if method == "manual":
            for k, u in enumerate(g):
                mdb.set_unit(i, ft, k, u)
        elif method != "default":
            mdb.apply_method([i], [ft], method, g)
mdb.save(out / "sample_muscles.json")
for m in mdb:
    print(m.name, mdb.derived(m))
