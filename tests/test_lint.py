"""The tree passes ``ruff check`` with the configuration in pyproject.toml."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest


def test_ruff_check_is_clean():
    ruff = shutil.which("ruff") or shutil.which("ruff", path=str(Path(sys.executable).parent))
    if ruff is None:
        pytest.skip("ruff is not installed (it comes with the test extra)")
    proc = subprocess.run(
        [ruff, "check", "hybridvs", "tests", "scripts"], capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
