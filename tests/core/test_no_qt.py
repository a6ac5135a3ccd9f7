"""vm_core never imports Qt: its core tests run with PySide6 blocked."""
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

BLOCKER = r'''
import sys, importlib.abc
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("PySide6", "shiboken6", "pyqtgraph", "PyQt5", "PyQt6"):
            raise ImportError(f"{name} is blocked in this test")
        return None
sys.meta_path.insert(0, Block())
'''


def test_core_imports_and_core_tests_run_without_qt(tmp_path):
    code = BLOCKER + r'''
import vm_core, vm_core.cli, vm_core.commands, vm_core.io, vm_core.shipped
assert not any(m.startswith(("PySide6", "pyqtgraph")) for m in sys.modules)
import pytest
files = [str(p) for p in sys.argv[1:]]
# pytest-qt is not loaded here, so its ini options (qt_log_ignore ...) are unknown: not an error
sys.exit(pytest.main(["-q", "-p", "no:cacheprovider", "-W", "ignore::pytest.PytestConfigWarning", *files]))
'''
    files = [HERE / f for f in ("test_fibertypes.py", "test_muscles.py", "test_io.py", "test_cli_core.py")]
    # no plugin autoload: pytest-qt would import Qt itself
    env = dict(__import__("os").environ, PYTEST_DISABLE_PLUGIN_AUTOLOAD="1")
    r = subprocess.run([sys.executable, "-c", code, *map(str, files)], capture_output=True, text=True,
                       cwd=HERE.parent.parent, env=env, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert " passed" in r.stdout
