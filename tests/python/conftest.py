"""Paths for the Python tests. ctest (tests/CMakeLists.txt, Python.Pytest) sets them from the
build; run by hand (`/usr/bin/python3 -m pytest tests/python -q`) they default to build/."""

import os
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "python"))

BUILD = os.path.join(ROOT, "build")


def _path(variable, default):
    return os.environ.get(variable) or default


@pytest.fixture(scope="session")
def plugin_path():
    path = _path("EDGESTAMP_PLUGIN", os.path.join(BUILD, "lib", "libedgestamp_estimators.so"))
    assert os.path.isfile(path), f"{path}: build the plugin first, or set EDGESTAMP_PLUGIN"
    return path


@pytest.fixture(scope="session")
def cli_path():
    path = _path("EDGESTAMP_CLI", os.path.join(BUILD, "bin", "edgestamp"))
    assert os.path.isfile(path), f"{path}: build the CLI first, or set EDGESTAMP_CLI"
    return path


def fixture_file(variable, name):
    """A loader fixture library of tests/CMakeLists.txt (build/tests/fixtures/, or build/lib/
    in older trees); ctest names it in `variable`."""
    default = os.path.join(BUILD, "tests", "fixtures", name)
    if not os.path.isfile(default):
        default = os.path.join(BUILD, "lib", name)
    path = _path(variable, default)
    assert os.path.isfile(path), f"{path}: build the test fixtures first, or set {variable}"
    return path


@pytest.fixture(scope="session")
def plugin(plugin_path):
    import edgestamp
    return edgestamp.Plugin(plugin_path)
