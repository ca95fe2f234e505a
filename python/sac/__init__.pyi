"""Type stubs of the package ``sac`` (python/sac/__init__.py)."""

from dataclasses import dataclass
from typing import Any, Dict, Iterable, Optional

import numpy as np

from ._sac import Controller as Controller
from ._sac import Scenario as Scenario
from ._sac import ScenarioError as ScenarioError
from ._sac import load_scenario as load_scenario

def structured(values: np.ndarray, columns: Iterable[str]) -> np.ndarray: ...
@dataclass(frozen=True)
class Run:
    controller: str
    metrics: Dict[str, Any]
    log: np.ndarray

def simulate(path: str, controllers: Optional[Iterable[str]] = None) -> Dict[str, Run]: ...
