"""The package README's generated parts are those of the committed results."""

import subprocess
import sys

from conftest import REPO


def test_the_torchrl_table_is_that_of_the_committed_runs():
    script = REPO / "crates" / "pyenv" / "examples" / "torchrl_report.py"
    done = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_the_benchmarl_table_is_that_of_the_committed_runs():
    script = REPO / "crates" / "pyenv" / "examples" / "benchmarl_report.py"
    done = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
