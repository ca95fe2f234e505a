"""Type stubs of the compiled extension ``sac._sac`` (python/src/lib.rs)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = Union[npt.ArrayLike, Sequence[float]]

class ScenarioError(Exception):
    """A scenario that cannot be read, parsed or validated.

    ``str(e)`` is the command line's message: ``scenario FILE, line N: [section] key: ...``.
    """

    file: str
    line: Optional[int]
    key: Optional[str]
    message: str

class Scenario:
    """A scenario file, read and validated."""

    @property
    def file(self) -> str: ...
    @property
    def dt(self) -> float:
        """``[sim] dt``: the controller sample time [s] (the plant steps dt / plant_substeps)."""
    @property
    def plant_substeps(self) -> int:
        """``[sim] plant_substeps``: RK4 steps of the plant per sample, the torque held (1 if unset)."""
    @property
    def duration(self) -> float:
        """``[sim] duration`` [s]."""
    @property
    def steps(self) -> int:
        """The steps of a run: round(duration / dt) + 1."""
    @property
    def controllers(self) -> List[str]:
        """The controller sections present in the file."""
    @property
    def joints(self) -> int:
        """N, the arm's joints."""
    @property
    def axes(self) -> List[str]:
        """The task axes by name."""
    @property
    def columns(self) -> List[str]:
        """The CSV log's columns, in order."""
    @property
    def has_faults(self) -> bool:
        """True when the file has a ``[faults]`` section."""
    @property
    def has_board(self) -> bool:
        """True when ``[sensor]``, ``[actuator]`` or ``[sim] jitter_s`` make the board other than ideal."""
    @property
    def two_link(self) -> Optional[Dict[str, List[float]]]:
        """The paper's arm: ``mass``, ``length``, ``com``, ``inertia``; None for a URDF robot."""
    @property
    def urdf(self) -> Optional[Dict[str, Any]]:
        """A URDF robot: ``file``, ``base_link``, ``tip_link``, ``tip_offset``, ``gravity``,
        ``task_axes``; None for the two-link arm."""
    @property
    def damping(self) -> List[float]:
        """The plant's viscous damping b_i per joint [N·m·s/rad]."""
    @property
    def friction(self) -> List[float]:
        """The plant's Coulomb friction f_i per joint [N·m], acting as f tanh(q̇ / v_s)."""
    @property
    def friction_velocity(self) -> List[float]:
        """The Coulomb term's smoothing speed v_s per joint [rad/s]."""
    @property
    def armature(self) -> List[float]:
        """The plant's armature J_i per joint [kg·m²], added to M(q)'s diagonal."""
    @property
    def stops(self) -> Optional[Tuple[List[float], List[float]]]:
        """The plant's stops, (lower, upper) per joint [rad] (±inf for a joint without); None
        when no joint has one."""
    @property
    def torque_limit(self) -> Optional[List[float]]:
        """The actuator's clamp per joint [N·m] (URDF effort limits, ``[faults] torque_limit``,
        the smaller of each); None when the torque is not clamped."""
    def controller(self, name: str) -> Controller:
        """Controller ``name`` built from the file's section, at rest at ``start_joints()``."""
    def desired(self, t: float) -> npt.NDArray[np.float64]:
        """The path at ``t``: shape (2, P), positions then velocities."""
    def start_joints(self) -> npt.NDArray[np.float64]:
        """The start configuration the command line uses (N values)."""
    def metrics(self, log: npt.ArrayLike) -> Dict[str, Any]:
        """The metrics of a log of one's own (columns in the order of ``columns``)."""

class Controller:
    """A controller of a scenario with its state."""

    @property
    def name(self) -> str: ...
    @property
    def joints(self) -> int: ...
    def reset(self, q0: ArrayLike) -> None:
        """Restarts at rest at joint angles ``q0``."""
    def step(self, q: ArrayLike, q_dot: ArrayLike, u_m: ArrayLike) -> npt.NDArray[np.float64]:
        """One control step; returns the N joint torques (zero, with ``last["fault"]`` set, on a
        NaN or infinite input)."""
    @property
    def last(self) -> Optional[Dict[str, Any]]:
        """``e_y``, ``y_m`` (2, P), ``force`` (P), ``gains``, ``fault``, ``saturated``."""

def load_scenario(path: str) -> Scenario:
    """Reads and validates a scenario file; raises ScenarioError."""

def _simulate(
    path: str, controllers: Optional[List[str]] = None
) -> List[Tuple[str, Dict[str, Any], npt.NDArray[np.float64]]]: ...
