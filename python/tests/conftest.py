"""Shared paths and the command line's outputs for the package's tests."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Dict

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "crates" / "sim" / "scenarios"
PAPER = SCENARIOS / "paper.toml"

sys.path.insert(0, str(ROOT / "python" / "examples"))


def shortened(tmp_path: Path, name: str, seconds: float, **sections: Dict[str, object]) -> Path:
    """A copy of scenario `name` in tmp_path that runs `seconds`, its URDF path (if any) made
    absolute, with the keys of `sections` (e.g. ``plant={"damping": [1.0, 2.0]}``) added at the
    top of their sections."""
    text = (SCENARIOS / name).read_text()
    start = text.index("duration = ")
    text = text[:start] + f"duration = {seconds}" + text[text.index("\n", start) :]
    if 'urdf = "' in text:
        start = text.index('urdf = "') + len('urdf = "')
        end = text.index('"', start)
        text = text[:start] + str((SCENARIOS / text[start:end]).resolve()) + text[end:]
    for section, keys in sections.items():
        header = f"[{section}]\n"
        at = text.index(header) + len(header)
        lines = "".join(f"{k} = {v!r}\n" for k, v in keys.items())
        text = text[:at] + lines + text[at:]
    path = tmp_path / name
    path.write_text(text)
    return path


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
