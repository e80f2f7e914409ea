"""Shared fixtures: the program the module is compared with, and the shipped data."""

import json
import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("PZT_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
PROGRAM = pathlib.Path(os.environ.get("PZT_PROGRAM", SOURCE / "build" / "pzt"))
GENERATED = SOURCE / "datasets" / "generated"
P885 = SOURCE / "datasets" / "piezo-pi-p885"


def run_program(*args, check=True):
    """Runs build/pzt with these arguments; returns the completed process."""
    done = subprocess.run([str(PROGRAM), *map(str, args)], capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"pzt {' '.join(map(str, args))} exited {done.returncode}: {done.stderr}")
    return done


def read_json(path):
    with open(path) as f:
        return json.load(f)


@pytest.fixture(scope="session")
def program():
    if not PROGRAM.exists():
        pytest.fail(f"{PROGRAM} not built (cmake --build build --target pzt)")
    return run_program
