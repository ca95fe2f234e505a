"""`sac.simulate` is the command line's run: the same metrics.json and the same CSV logs.

Both sides print floats as their shortest round-trip text (serde_json, the csv crate), so "to
the printed digits" is exact equality of the parsed values.
"""

from __future__ import annotations

import json

import numpy as np

import sac
from conftest import PAPER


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


def test_simulate_runs_the_controllers_asked_for_in_the_order_asked():
    runs = sac.simulate(str(PAPER), controllers=["dmsac", "dsac"])
    assert list(runs) == ["dmsac", "dsac"]
    assert runs["dsac"].metrics == sac.simulate(str(PAPER), ["dsac"])["dsac"].metrics


def test_metrics_of_a_run_s_own_log_are_its_metrics():
    sc = sac.load_scenario(str(PAPER))
    run = sac.simulate(str(PAPER), ["fuzzy"])["fuzzy"]
    assert sc.metrics(run.log) == run.metrics
