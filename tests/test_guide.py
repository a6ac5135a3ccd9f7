"""docs/guide.md: every command-line and Python snippet runs as written.

Blocks marked ``<!-- not run: ... -->`` (install, the GUI) are skipped; every
other ``sh`` block line must be a ``virtual-muscle`` command, run in a
scratch folder holding a copy of ``resources/``, and the ``python`` blocks
run there in order, in one namespace."""
from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from vm_core.model.fmu import find_compiler

ROOT = Path(__file__).resolve().parent.parent
GUIDE = ROOT / "docs" / "guide.md"
_BLOCK = re.compile(r"(<!--\s*not run:[^>]*-->\s*\n)?```(\w+)\n(.*?)```", re.S)


def guide_blocks():
    """(language, code, skipped) of each fenced block, in order."""
    return [(m.group(2), m.group(3), bool(m.group(1))) for m in _BLOCK.finditer(GUIDE.read_text())]


def test_guide_links_and_figures_exist():
    text = GUIDE.read_text()
    for img in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text):
        assert (GUIDE.parent / img).is_file(), f"missing figure {img} (run docs/make_figures.py)"
    assert "docs/guide.md" in (ROOT / "README.md").read_text()


@pytest.mark.skipif(find_compiler() is None, reason="the guide's FMU needs a C compiler")
def test_guide_snippets_run(tmp_path, monkeypatch):
    pytest.importorskip("fmpy")
    shutil.copytree(ROOT / "resources", tmp_path / "resources")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    namespace: dict = {}
    ran = {"sh": 0, "python": 0}
    monkeypatch.chdir(tmp_path)
    for lang, code, skipped in guide_blocks():
        if skipped or lang not in ran:
            continue
        if lang == "sh":
            for line in code.strip().splitlines():
                words = shlex.split(line, comments=True)
                assert words and words[0] == "virtual-muscle", f"unmarked shell line: {line}"
                r = subprocess.run([sys.executable, "-m", "vm_core.cli"] + words[1:], env=env,
                                   capture_output=True, text=True, timeout=300)
                assert r.returncode == 0, f"{line}\n{r.stderr}"
        else:
            exec(compile(code, f"{GUIDE.name} python block", "exec"), namespace)
        ran[lang] += 1
    assert ran["sh"] >= 4 and ran["python"] >= 3, ran
    assert (tmp_path / "Brachialis.fmu").is_file() and (tmp_path / "tetanus.png").is_file()
