"""Shared fixtures of the Python suite (tests/python, run by ctest: tests/CMakeLists.txt).

The package comes from PYTHONPATH (build/python); the CLI the round trips compare against from
STABILIS_CLI, the bundled problems from STABILIS_SOURCE_DIR (both set by ctest).
"""
import json
import os
import subprocess

import pytest

SOURCE_DIR = os.environ.get("STABILIS_SOURCE_DIR",
                            os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
CLI = os.environ.get("STABILIS_CLI", os.path.join(SOURCE_DIR, "build", "bin", "stabilis"))


def problem_path(name):
    return os.path.join(SOURCE_DIR, "problems", name + ".yaml")


def run_cli(*args, check_exit=None):
    """Runs the CLI; returns (exit code, stdout, stderr)."""
    proc = subprocess.run([CLI, *args], capture_output=True, text=True, timeout=600)
    if check_exit is not None:
        assert proc.returncode == check_exit, (proc.returncode, proc.stdout, proc.stderr)
    return proc.returncode, proc.stdout, proc.stderr


def cli_json(*args, exit_codes=(0, 1)):
    code, out, err = run_cli(*args, "--json")
    assert code in exit_codes, (code, err)
    return json.loads(out)


@pytest.fixture(scope="session")
def stabilis():
    import stabilis as module
    return module
