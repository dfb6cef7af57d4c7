"""ruff and mypy (strict, over the package, the tests and the scripts) as tests: `make test` is one pytest
run, and under pytest-xdist mypy's minute on one core overlaps the other tests instead of preceding them."""

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
BIN = Path(sys.executable).parent
CODE = ["pigi_sapien", "tests", "scripts"]


def _run(*command: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=900)


def test_ruff_finds_nothing_and_the_code_is_formatted() -> None:
    check = _run(str(BIN / "ruff"), "check", *CODE)
    assert check.returncode == 0, check.stdout + check.stderr
    formatted = _run(str(BIN / "ruff"), "format", "--check", *CODE)
    assert formatted.returncode == 0, formatted.stdout + formatted.stderr


def test_mypy_strict_finds_nothing() -> None:
    result = _run(str(BIN / "mypy"))  # files and settings from pyproject.toml
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.startswith("Success: no issues found")
