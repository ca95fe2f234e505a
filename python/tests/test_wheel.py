"""The package as `pip install` of the wheel leaves it: `cargo xtask py` builds the abi3 wheel,
installs it into a fresh environment whose PATH has no Rust toolchain and sets $SAC_WHEEL to
the wheel it installed. Without $SAC_WHEEL (pytest run by hand on a development install) these
checks are skipped."""

from __future__ import annotations

import os
import shutil
import sys
from importlib import metadata
from pathlib import Path

import pytest

import sac

WHEEL = os.environ.get("SAC_WHEEL")
pytestmark = pytest.mark.skipif(not WHEEL, reason="$SAC_WHEEL is not set (not a wheel test run)")


def test_no_rust_toolchain_is_on_path():
    for tool in ("cargo", "rustc", "rustup"):
        assert shutil.which(tool) is None, f"{tool} is on PATH: {shutil.which(tool)}"
    cargo_bin = Path.home() / ".cargo" / "bin"
    assert str(cargo_bin) not in os.environ["PATH"].split(os.pathsep)


def test_sac_is_the_installed_wheel_not_the_source_tree():
    package = Path(sac.__file__).resolve()
    assert Path(sys.prefix).resolve() in package.parents, f"sac imported from {package}"
    assert "site-packages" in package.parts
    # The distribution pip recorded is the one built from this wheel (name and version in its
    # file name: sac-0.1.0-cp39-abi3-<platform>.whl).
    name, version = Path(WHEEL).name.split("-")[:2]
    assert name == "sac"
    assert metadata.version("sac") == version


def test_the_extension_is_abi3():
    # CPython's stable-ABI extensions are named `*.abi3.so`; a version-specific build would be
    # `*.cpython-3XY-<platform>.so` and load on one Python version only.
    extension = Path(sac._sac.__file__).name
    assert extension.endswith(".abi3.so"), extension
    assert "cp39-abi3" in Path(WHEEL).name, WHEEL
