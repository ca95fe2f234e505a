"""Simple adaptive control of robot manipulators, from Python.

The controllers (DSAC, DMSAC, the fuzzy controller) and the simulation harness are the Rust
crates of this repository; this package calls them through a compiled extension (``sac._sac``).

    >>> import sac
    >>> sc = sac.load_scenario("crates/sim/scenarios/paper.toml")
    >>> ctrl = sc.controller("dsac")
    >>> tau = ctrl.step(sc.start_joints(), [0.0, 0.0], sc.desired(0.0))
    >>> runs = sac.simulate("crates/sim/scenarios/paper.toml")
    >>> runs["dsac"].metrics["rms_error_m"]

Scenario files are those of ``sac-sim`` (crates/sim/scenarios/); errors in them raise
:class:`ScenarioError` with the command line's message (file, line, key).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Iterable, Optional

import numpy as np

from ._sac import Controller, Scenario, ScenarioError, load_scenario
from ._sac import _simulate

__all__ = [
    "Controller",
    "Run",
    "Scenario",
    "ScenarioError",
    "load_scenario",
    "simulate",
    "structured",
]


def structured(values: np.ndarray, columns: Iterable[str]) -> np.ndarray:
    """A (rows, columns) float64 array as a structured array with one float64 field per column.

    The result is a view of ``values`` (no copy): ``log["x"]`` is the column ``x``.
    """
    columns = list(columns)
    values = np.ascontiguousarray(values, dtype=np.float64).reshape(-1, len(columns))
    dtype = np.dtype([(c, np.float64) for c in columns])
    return values.view(dtype).reshape(-1)


@dataclass(frozen=True)
class Run:
    """One controller's closed-loop run of a scenario.

    Attributes:
        controller: "dsac", "dmsac" or "fuzzy".
        metrics: the run's figures of merit, the same dict as that controller's entry in the
            command line's ``metrics.json``.
        log: the rows of the command line's CSV log (every ``[output] every``-th step), a numpy
            structured array whose fields are the CSV's columns (``t``, ``q1``, …, ``tau2``).
    """

    controller: str
    metrics: Dict[str, Any]
    log: np.ndarray


def simulate(path: str, controllers: Optional[Iterable[str]] = None) -> Dict[str, Run]:
    """Runs a scenario file's controllers as ``sac-sim --scenario PATH`` does (``[faults]``
    included), without writing any file.

    Args:
        path: the scenario file.
        controllers: the names to run (default: every controller section in the file).

    Returns:
        A dict controller name -> :class:`Run`, in the command line's order.

    Raises:
        ScenarioError: the file cannot be read or is invalid (the command line's message).
        KeyError: a controller the file does not configure.

    The computation releases the GIL: runs of several scenarios in threads proceed in parallel.
    """
    names = None if controllers is None else list(controllers)
    sc = load_scenario(path)
    columns = sc.columns
    return {
        name: Run(controller=name, metrics=metrics, log=structured(values, columns))
        for name, metrics, values in _simulate(path, names)
    }
