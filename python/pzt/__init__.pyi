# Type stubs of the pzt module (python/src/*.cpp); docs/python.md is the manual.
import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, "os.PathLike[str]"]
Array = npt.ArrayLike
LogLike = Union[PathLike, "Log", Tuple[Array, Array, Array]]
PlantLike = Union["Fit", PathLike, Mapping[str, float]]
GainsLike = Union["Gains", PathLike, Mapping[str, Any]]

class InputError(ValueError):
    """A bad file: the message names the file, line and field."""

class UnusableResult(RuntimeError):
    """A verified controller that must not be deployed (the program's exit 3)."""

class Log:
    """A log in SI units; t_s, u and y are read-only views of its arrays."""
    def __init__(self, t_s: Array, u: Array, y: Array, name: str = "<arrays>") -> None: ...
    @property
    def file(self) -> str: ...
    @property
    def t_s(self) -> npt.NDArray[np.float64]: ...
    @property
    def u(self) -> npt.NDArray[np.float64]: ...
    @property
    def y(self) -> npt.NDArray[np.float64]: ...
    @property
    def input_unit(self) -> str: ...
    def __len__(self) -> int: ...

def read_log(
    path: PathLike,
    *,
    time_col: str = ...,
    input_col: str = ...,
    output_col: str = ...,
    rate: float = ...,
    time_unit: str = ...,
    input_unit: str = ...,
    output_unit: str = ...,
    min_samples: int = ...,
) -> Log: ...

class Fit:
    """The fit of identify(); to_dict() is the program's fit.json."""
    @property
    def model(self) -> str: ...
    @property
    def parameters(self) -> Dict[str, float]: ...
    @property
    def free(self) -> List[str]: ...
    @property
    def std_error(self) -> Optional[Dict[str, float]]: ...
    @property
    def intervals(self) -> Optional[Dict[str, List[float]]]: ...
    @property
    def diagnostics(self) -> Dict[str, Any]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def logs(self) -> List[Dict[str, Any]]: ...
    @property
    def converged(self) -> bool: ...
    @property
    def validation_predictions(self) -> List[npt.NDArray[np.float64]]: ...
    def predict(self, t_s: Array, u: Array, log: Optional[int] = None) -> npt.NDArray[np.float64]: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def save(self, path: PathLike) -> None: ...

def identify(
    logs: Union[LogLike, Sequence[LogLike]],
    *,
    model: str = "piezo-stage",
    initial_state: str = "auto",
    input_hold: str = "linear",
    skip_samples: int = 0,
    gaps: str = "split",
    gap_factor: float = 5.0,
    free: Union[str, Sequence[str]] = ...,
    fix: Union[Mapping[str, float], Sequence[str]] = ...,
    start: Union[Mapping[str, float], Sequence[str]] = ...,
    bounds: Union[Mapping[str, Tuple[Optional[float], Optional[float]]], Sequence[str]] = ...,
    spec: PathLike = ...,
    loss: str = "none",
    loss_scale: float = 1e-7,
    screening_starts: int = 8,
    always_search: bool = False,
    multistart: int = 0,
    seed: int = 1,
    max_iterations: int = 200,
    threads: int = 1,
    validate: Union[LogLike, Sequence[LogLike], None] = None,
    **read_options: Any,
) -> Fit: ...

def simulate(
    *,
    plant: Optional[PlantLike] = None,
    model: Optional[PlantLike] = None,
    gains: Optional[GainsLike] = None,
    kp: Optional[float] = None,
    ki: Optional[float] = None,
    kd: Optional[float] = None,
    mode: Optional[str] = None,
    signal: str = "step:amplitude=80",
    t_end: float = 1.0,
    sample_interval: float = 1e-5,
    u_limit: Optional[Tuple[float, float]] = None,
    integrator: str = "expcol",
    tolerance: float = ...,
) -> Dict[str, Any]: ...

class Gains:
    """Tuned gains with the controller and plant they were tuned on (gains.json)."""
    @property
    def kp(self) -> float: ...
    @property
    def ki(self) -> float: ...
    @property
    def kd(self) -> float: ...
    @property
    def cost(self) -> Optional[float]: ...
    @property
    def history(self) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def save(self, path: PathLike) -> None: ...
    @staticmethod
    def load(path: PathLike) -> "Gains": ...

def tuner_names() -> List[str]: ...
def tune(
    *,
    plant: Optional[PlantLike] = None,
    model: Optional[PlantLike] = None,
    tuner: str,
    index: str,
    budget: int = 1000,
    seed: int = 1,
    threads: int = 1,
    params: Union[None, str, Mapping[str, Any], Sequence[str]] = None,
    bounds: str = "",
    u_limit: Optional[Tuple[Optional[float], Optional[float]]] = None,
    anti_windup: str = "clamping",
    mode: str = "hybrid",
    scenarios: Sequence[str] = (),
    t_end: float = 1.0,
    index_unit: str = "V",
    max_overshoot: float = ...,
    patience: int = 0,
    robust: int = 0,
    robust_stat: str = "mean",
    robust_seed: int = 1,
    robust_check: int = 20,
    progress: Optional[Callable[[int, int, float], Optional[bool]]] = None,
    target: Optional[str] = None,
    ts: float = 1e-4,
    computation_delay: bool = False,
    ros_distro: str = ...,
    error_previous_target: bool = False,
    tf: float = 0.0,
    max_du_rms: float = ...,
    max_ringing_pp: float = ...,
    max_crossover: float = ...,
    derivative_noise: float = 0.0,
    ringing_penalty: float = ...,
    sensor_noise: float = 0.0,
    sensor_quantum: float = 0.0,
    sensor_seed: int = 1,
    initial_state: str = ...,
) -> Gains: ...

def export_formats() -> List[str]: ...
def export(
    gains: GainsLike,
    *,
    format: str,
    ts: float = ...,
    unit: str = "um",
    integral_method: str = "tustin",
    derivative_method: str = "backward-euler",
    tf: float = 0.0,
    dof: str = "stage_x",
    ros_distro: str = ...,
    error_previous_target: bool = False,
    mode: Optional[str] = None,
    observer_drive: Optional[str] = None,
    anti_windup: Optional[str] = None,
    u_limit: Optional[Tuple[float, float]] = None,
    plant: Optional[PlantLike] = None,
    scenario: str = "",
    t_end: float = 1.0,
    index: str = "IAE",
    computation_delay: bool = False,
    initial_state: str = ...,
    verify: bool = False,
    max_degradation: float = 50.0,
) -> str: ...
def verify(gains: GainsLike, *, format: str, **options: Any) -> Dict[str, Any]:
    """The record of `pzt export --verify`; options: export's (verify and max_degradation aside)."""
    ...
