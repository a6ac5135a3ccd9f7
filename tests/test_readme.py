"""The README's promise: CI runs exactly the README's test command."""
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_ci_runs_exactly_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text().strip().splitlines()
    command = ci[-1]
    assert "pytest" in command and command in readme


def test_readme_install_command_opens_the_muscle_app():
    readme = (ROOT / "README.md").read_text()
    assert ".venv/bin/pip install . && .venv/bin/vm-muscles" in readme
