"""`sac.simulate` is the command line's run: the same metrics.json and the same CSV logs.

Both sides print floats as their shortest round-trip text (serde_json, the csv crate), so "to
the printed digits" is exact equality of the parsed values.
"""

from __future__ import annotations

import json

import numpy as np

import sac
from conftest import PAPER, run_cli, shortened


def test_metrics_equal_the_cli_metrics_json(paper_cli):
    cli = json.loads((paper_cli / "metrics.json").read_text())
    runs = sac.simulate(str(PAPER))
    assert sorted(runs) == sorted(cli)
    for name, run in runs.items():
        assert run.metrics == cli[name], name


def test_logs_equal_the_cli_csv(paper_cli):
    runs = sac.simulate(str(PAPER))
    for name, run in runs.items():
        path = paper_cli / f"{name}.csv"
        header = path.read_text().splitlines()[0].split(",")
        assert list(run.log.dtype.names) == header
        cli = np.loadtxt(path, delimiter=",", skiprows=1)
        ours = sac.structured(cli, header)
        assert ours.shape == run.log.shape
        for column in header:
            np.testing.assert_array_equal(run.log[column], ours[column], err_msg=f"{name}.{column}")


def test_a_robot_with_joint_limits_equals_the_cli(tmp_path):
    # The Panda's URDF limits apply by default: metrics.json gains limit_steps and
    # velocity_limit_steps per joint, the CSV logs the applied torques after the effort clamp.
    path = shortened(tmp_path, "panda.toml", 0.5)
    out = tmp_path / "out"
    r = run_cli("--scenario", str(path), "--out", str(out))
    assert r.returncode == 0, r.stderr
    cli = json.loads((out / "metrics.json").read_text())
    sc = sac.load_scenario(str(path))
    assert sc.torque_limit == [87.0] * 4 + [12.0] * 3 and sc.stops is not None
    runs = sac.simulate(str(path))
    assert sorted(runs) == sorted(cli)
    for name, run in runs.items():
        assert run.metrics == cli[name], name
        assert run.metrics["limit_steps"] == [0] * 7, name
        csv = out / f"{name}.csv"
        header = csv.read_text().splitlines()[0].split(",")
        assert list(run.log.dtype.names) == header and header[-1] == "tau_applied7"
        logged = sac.structured(np.loadtxt(csv, delimiter=",", skiprows=1), header)
        for column in header:
            np.testing.assert_array_equal(run.log[column], logged[column], err_msg=f"{name}.{column}")


def test_simulate_runs_the_controllers_asked_for_in_the_order_asked():
    runs = sac.simulate(str(PAPER), controllers=["dmsac", "dsac"])
    assert list(runs) == ["dmsac", "dsac"]
    assert runs["dsac"].metrics == sac.simulate(str(PAPER), ["dsac"])["dsac"].metrics


def test_metrics_of_a_run_s_own_log_are_its_metrics():
    sc = sac.load_scenario(str(PAPER))
    run = sac.simulate(str(PAPER), ["fuzzy"])["fuzzy"]
    assert sc.metrics(run.log) == run.metrics
