"""Regenerate the pictures of docs/guide.md with the project's own tools:
``virtual-muscle plot`` and the editors' ``--screenshot``.

    python docs/make_figures.py        (from the top folder of the checkout)

Runs the commands through the current interpreter with this checkout first
on the path, so it works installed or not.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
IMG = ROOT / "docs" / "img"
DB = "resources/databases/sample_muscles.json"

FIGURES = [
    ("vm-fibertypes.png", ["vm_gui.fibertypes.app", "resources/databases/human_fiber_types.json",
                           "--screenshot"]),
    ("vm-muscles.png", ["vm_gui.muscles.app", "--screenshot"]),
    ("brachialis-tetanus.png", ["vm_core.cli", "plot", DB, "--muscle", "Brachialis",
                                "--protocol", "tetanus", "-o"]),
    ("brachialis-force-length.png", ["vm_core.cli", "plot", DB, "--muscle", "Brachialis",
                                     "--protocol", "force-length", "-o"]),
    ("ramp-natural-discrete.png", ["vm_core.cli", "plot", DB, "--muscle", "Song App E",
                                   "--protocol", "activation-ramp", "--recruitment",
                                   "natural-discrete", "-o"]),
    ("ramp-natural-continuous.png", ["vm_core.cli", "plot", DB, "--muscle", "Song App E",
                                     "--protocol", "activation-ramp", "--recruitment",
                                     "natural-continuous", "-o"]),
]


def main() -> int:
    IMG.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen",
               PYTHONPATH=os.pathsep.join([str(ROOT)] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    for name, args in FIGURES:
        out = IMG / name
        cmd = [sys.executable, "-m"] + args + [str(out)]
        print(" ".join(cmd[2:]), flush=True)
        r = subprocess.run(cmd, cwd=ROOT, env=env)
        if r.returncode != 0 or not out.is_file():
            print(f"failed: {name}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
