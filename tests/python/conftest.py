"""Shared fixtures of the Python binding tests (run by ctest with PYTHONPATH=<build>/python,
HEXAPOSE_EXE the CLI binary of the same build, HEXAPOSE_SOURCE_DIR the repository)."""
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("HEXAPOSE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


@pytest.fixture(scope="session")
def cli():
    """Runs the `hexapose` binary of the same build; returns the CompletedProcess."""
    exe = os.environ.get("HEXAPOSE_EXE")
    if not exe:
        pytest.fail("HEXAPOSE_EXE is not set (ctest sets it to the build's hexapose binary)")

    def run(*args, check=True):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            pytest.fail(f"hexapose {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
        return p

    return run
