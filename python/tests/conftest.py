"""Shared paths and the command line's outputs for the package's tests."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "crates" / "sim" / "scenarios"
PAPER = SCENARIOS / "paper.toml"

sys.path.insert(0, str(ROOT / "python" / "examples"))


def sac_sim() -> Path:
    """The command line: $SAC_SIM (what `cargo xtask py` builds), else the workspace's debug
    build, built now if missing."""
    given = os.environ.get("SAC_SIM")
    if given:
        return Path(given)
    exe = ROOT / "target" / "debug" / "sac-sim"
    if not exe.exists():
        subprocess.run(["cargo", "build", "-q", "-p", "sac-sim"], cwd=ROOT, check=True)
    return exe


def run_cli(*args: str) -> subprocess.CompletedProcess:
    """`sac-sim ARGS`, its output captured."""
    return subprocess.run([str(sac_sim()), *args], capture_output=True, text=True, cwd=ROOT)


@pytest.fixture(scope="session")
def paper_cli(tmp_path_factory) -> Path:
    """The directory of `sac-sim --scenario paper.toml`: metrics.json and one CSV per controller."""
    out = tmp_path_factory.mktemp("paper") / "out"
    r = run_cli("--scenario", str(PAPER), "--out", str(out))
    assert r.returncode == 0, r.stderr
    return out
