"""Bad scenario files raise `sac.ScenarioError` with the command line's message."""

from __future__ import annotations

import pytest

import sac
from conftest import PAPER, run_cli


def broken(tmp_path, old: str, new: str):
    text = PAPER.read_text()
    assert old in text
    path = tmp_path / "broken.toml"
    path.write_text(text.replace(old, new, 1))
    return path


def line_of(path, needle: str) -> int:
    return next(i for i, l in enumerate(path.read_text().splitlines(), 1) if l.startswith(needle))


@pytest.mark.parametrize(
    "old, new, key",
    [
        ("dt = 0.001", "dt = -0.001", "dt = "),
        ("zeta = 0.9", "zeta = 0.9\nzetta = 1.0", "zetta"),
        ("side = 12.6", "side = 40.0", "side"),
    ],
)
def test_the_message_is_the_cli_s_with_file_line_and_key(tmp_path, old, new, key):
    path = broken(tmp_path, old, new)
    with pytest.raises(sac.ScenarioError) as e:
        sac.load_scenario(str(path))
    message = str(e.value)
    line = line_of(path, key)
    assert message.startswith(f"scenario {path}, line {line}: ")
    assert e.value.file == str(path) and e.value.line == line
    cli = run_cli("--scenario", str(path), "--out", str(tmp_path / "out"))
    assert cli.returncode == 2
    assert cli.stderr.strip() == f"error: {message}"
    with pytest.raises(sac.ScenarioError, match="line"):
        sac.simulate(str(path))


def test_a_missing_file_is_a_scenario_error(tmp_path):
    with pytest.raises(sac.ScenarioError, match="cannot read the file") as e:
        sac.load_scenario(str(tmp_path / "none.toml"))
    assert e.value.line is None
