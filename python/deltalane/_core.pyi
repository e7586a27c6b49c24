"""Type stubs of the native module (see src/python/)."""

from os import PathLike
from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str

class DeltalaneError(ValueError): ...
class ScenarioError(DeltalaneError): ...

class Scenario:
    name: str
    description: str
    path: str
    hash: str
    t0: float
    tf: float
    delta: float
    segments: int
    allocation: str
    start: tuple[float, float]
    goal: tuple[float, float]
    def goal_spec(self) -> dict[str, Any]: ...
    def ego(self) -> dict[str, Any]: ...
    def road(self) -> dict[str, Any] | None: ...
    def bounds(self) -> tuple[tuple[float, float] | None, tuple[float, float] | None]: ...
    def var_names(self) -> list[str]: ...
    def params(self) -> list[dict[str, Any]]: ...
    def obstacles(self) -> list[dict[str, Any]]: ...
    def moments_at(
        self, obstacle: int, x1: npt.NDArray[np.float64], x2: npt.NDArray[np.float64], t: float
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def risk_bound(
        self, obstacle: int, x1: npt.NDArray[np.float64], x2: npt.NDArray[np.float64], t: float
    ) -> npt.NDArray[np.float64]: ...
    def in_contour(
        self,
        obstacle: int,
        x1: npt.NDArray[np.float64],
        x2: npt.NDArray[np.float64],
        t: float,
        delta: float | None = None,
    ) -> npt.NDArray[np.bool_]: ...
    def expected_centre(self, obstacle: int, times: list[float]) -> list[tuple[float, float]]: ...

def load_scenario(path: str | PathLike[str]) -> Scenario: ...
def scenario_from_str(text: str, name: str = "<string>") -> Scenario: ...

class Plan:
    planner: str
    status: str
    certified: bool
    message: str
    waypoints: list[tuple[float, float]]
    times: list[float]
    length: float
    iterations: int
    solve_time_s: float
    delta: float
    accepted_by_planner: bool
    max_risk_bound: list[tuple[str, float]]
    def position(self, t: float) -> tuple[float, float]: ...
    def to_json(self, certificate: bool = False) -> str: ...

def plan_scenario(
    scenario: Scenario, delta: float | None = None, planner: str = "sos", segments: int | None = None
) -> Plan: ...
def planners() -> list[str]: ...
