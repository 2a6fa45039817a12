"""The code's own checks, run by the test suite so that the one test command checks everything: the import layers
and no cycles (import-linter, contracts in pyproject.toml), lint and format (ruff), types (mypy). docs/code.md says
what the layers are."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("ens3", "hinton", "datareader", "yars_compat", "tasks")


def _run(*command: str) -> subprocess.CompletedProcess:
    return subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=900)


def _tool(name: str) -> str:
    """The console script of a tool installed beside this Python (the test extra installs them)."""
    path = Path(sys.executable).with_name(name)
    if not path.exists():
        pytest.skip(f"{name} is not installed: pip install -e '.[test]'")
    return str(path)


def test_every_module_imports_only_the_layers_below_it_and_no_cycle():
    done = _run(_tool("lint-imports"), "--no-cache")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Contracts: 2 kept, 0 broken." in done.stdout


def test_the_code_passes_the_linter():
    done = _run(_tool("ruff"), "check", ".")
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_code_is_formatted():
    done = _run(_tool("ruff"), "format", "--check", ".")
    assert done.returncode == 0, done.stdout + done.stderr


@pytest.mark.slow
def test_the_five_packages_type_check():
    done = _run(_tool("mypy"), *PACKAGES)
    assert done.returncode == 0, done.stdout + done.stderr
