"""Type stubs of the compiled extension module srnpb._srnpb (checked by mypy.stubtest)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union, final, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

_Path = Union[str, PathLike[str]]
_PathSpec = Union[str, Mapping[str, Any]]
_F64 = NDArray[np.float64]

__version__: str
__all__ = [
    "Classification",
    "CourseFit",
    "DataError",
    "DivergedError",
    "FormatError",
    "Imitation",
    "Model",
    "ParameterError",
    "Recogniser",
    "Recognition",
    "SimulationError",
    "SrnpbError",
    "Step",
    "Trajectory",
    "__version__",
    "constant_velocity",
    "copy_last",
    "family",
    "imitate",
    "load",
    "one_step_rmse",
    "paper_table",
    "path_points",
    "presets",
    "read_bag",
    "resample",
    "rmse",
    "sample_period",
    "simulate",
    "simulate_walk",
    "train",
    "write_bag",
]

class SrnpbError(ValueError): ...
class DataError(SrnpbError): ...
class ParameterError(SrnpbError): ...
class DivergedError(SrnpbError): ...
class FormatError(SrnpbError): ...
class SimulationError(SrnpbError): ...

def simulate(
    path: _PathSpec,
    *,
    seed: Optional[int] = None,
    sway: Optional[float] = None,
    period: Optional[float] = None,
    sample: Optional[float] = None,
    physics_hz: Optional[float] = None,
    noise: Optional[float] = None,
) -> _F64: ...
def imitate(
    model: Model,
    xy: ArrayLike,
    *,
    t: Optional[ArrayLike] = None,
    time_unit: Optional[str] = None,
    start: Optional[ArrayLike] = None,
    window: Optional[int] = None,
    eta: Optional[float] = None,
    label_rule: Optional[Literal["nearest_pb", "window_error", "evidence"]] = None,
    seed: Optional[int] = None,
    sway: Optional[float] = None,
    period: Optional[float] = None,
    sample: Optional[float] = None,
    physics_hz: Optional[float] = None,
    noise: Optional[float] = None,
) -> Imitation: ...
def simulate_walk(
    path: _PathSpec,
    *,
    seed: Optional[int] = None,
    sway: Optional[float] = None,
    period: Optional[float] = None,
    sample: Optional[float] = None,
    physics_hz: Optional[float] = None,
    noise: Optional[float] = None,
) -> Trajectory: ...
def presets() -> List[str]: ...
def path_points(path: _PathSpec, spacing: float = 0.01) -> _F64: ...
def train(
    data: Union[Mapping[str, Union[ArrayLike, List[ArrayLike]]], Sequence[ArrayLike]],
    *,
    t: Union[Mapping[str, Union[ArrayLike, List[ArrayLike]]], Sequence[ArrayLike], None] = None,
    time_unit: Optional[str] = None,
    unit: Optional[str] = None,
    config: Union[str, Mapping[str, Any], None] = None,
    hidden: Optional[int] = None,
    pb: Optional[int] = None,
    encoding: Optional[str] = None,
    optimizer: Union[str, Mapping[str, Any], None] = None,
    epochs: Optional[int] = None,
    eta_bp: Optional[float] = None,
    eta_pb: Optional[float] = None,
    loss_target: Optional[float] = None,
    closed_loop: Optional[float] = None,
    window: Optional[int] = None,
    eta_r: Optional[float] = None,
    train_noise: Optional[float] = None,
    seed: int = 0,
    progress: bool = False,
    callback: Optional[Callable[[int, float], Optional[bool]]] = None,
    every: int = 1,
) -> Model: ...
def load(path: _Path) -> Model: ...
def rmse(actual: ArrayLike, predicted: ArrayLike) -> _F64: ...
def one_step_rmse(xy: ArrayLike, prediction: ArrayLike) -> _F64: ...
def copy_last(xy: ArrayLike) -> _F64: ...
def constant_velocity(xy: ArrayLike) -> _F64: ...
def resample(t: ArrayLike, xy: ArrayLike, period: float) -> _F64: ...
def sample_period(t: ArrayLike) -> float: ...
def _to_seconds(t: ArrayLike, column: str, time_unit: Optional[str] = None) -> _F64: ...
def paper_table() -> List[Dict[str, Any]]: ...
def family(walk: str) -> str: ...

@final
class Trajectory:
    @property
    def t(self) -> _F64: ...
    @property
    def xy(self) -> _F64: ...
    @property
    def heading(self) -> _F64: ...
    @property
    def meta(self) -> Dict[str, Any]: ...
    def to_csv(self, path: _Path) -> None: ...
    def to_csv_string(self) -> str: ...
    @staticmethod
    def read_csv(path: _Path, *, time_unit: Optional[str] = None) -> Trajectory: ...
    @staticmethod
    def from_csv_string(text: str, *, time_unit: Optional[str] = None) -> Trajectory: ...
    def __len__(self) -> int: ...
    def __array__(self, dtype: Any = None, copy: Optional[bool] = None) -> _F64: ...
    def __reduce__(self) -> Tuple[Any, Tuple[str]]: ...

def write_bag(path: _Path, walks: Mapping[str, Trajectory]) -> None: ...
@overload
def read_bag(
    path: _Path,
    *,
    topic: str,
    child_frame: Optional[str] = None,
    parent_frame: Optional[str] = None,
    labels: None = None,
    start: Optional[float] = None,
    end: Optional[float] = None,
) -> Trajectory: ...
@overload
def read_bag(
    path: _Path,
    *,
    topic: str,
    child_frame: Optional[str] = None,
    parent_frame: Optional[str] = None,
    labels: str,
    start: Optional[float] = None,
    end: Optional[float] = None,
) -> Dict[str, List[Trajectory]]: ...

@final
class Model:
    def __new__(cls, text: str) -> Model: ...
    @property
    def labels(self) -> List[str]: ...
    @property
    def pb(self) -> Dict[str, _F64]: ...
    @property
    def dim(self) -> int: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    @property
    def meta(self) -> Dict[str, Any]: ...
    @property
    def sample_period(self) -> Optional[float]: ...
    @property
    def unit(self) -> Optional[str]: ...
    def with_sample_period(self, period: Optional[float]) -> Model: ...
    def recognise(
        self,
        xy: ArrayLike,
        *,
        t: Optional[ArrayLike] = None,
        time_unit: Optional[str] = None,
        window: Optional[int] = None,
        eta: Optional[float] = None,
        start_pb: Optional[ArrayLike] = None,
        label_rule: Optional[Literal["nearest_pb", "window_error", "evidence"]] = None,
    ) -> Recognition: ...
    def classify(self, xy: ArrayLike) -> Classification: ...
    def recogniser(
        self,
        *,
        window: Optional[int] = None,
        eta: Optional[float] = None,
        start_pb: Optional[ArrayLike] = None,
        label_rule: Optional[Literal["nearest_pb", "window_error", "evidence"]] = None,
    ) -> Recogniser: ...
    def predict(self, xy: ArrayLike, pb: Union[str, ArrayLike, None] = None) -> _F64: ...
    def fit_course(self, xy: ArrayLike, primer: Optional[int] = None) -> CourseFit: ...
    def generate(
        self,
        pb: Union[str, ArrayLike],
        steps: int = 300,
        start: Optional[ArrayLike] = None,
        *,
        t: Optional[ArrayLike] = None,
        time_unit: Optional[str] = None,
    ) -> _F64: ...
    def forecast(
        self,
        prefix: ArrayLike,
        horizon: int = 30,
        *,
        t: Optional[ArrayLike] = None,
        time_unit: Optional[str] = None,
        window: Optional[int] = None,
        eta: Optional[float] = None,
        start_pb: Optional[ArrayLike] = None,
        label_rule: Optional[Literal["nearest_pb", "window_error", "evidence"]] = None,
    ) -> _F64: ...
    def nearest(self, pb: ArrayLike) -> Tuple[str, float, Dict[str, float]]: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> Model: ...
    def save(self, path: _Path) -> None: ...
    @staticmethod
    def load(path: _Path) -> Model: ...
    def __getstate__(self) -> str: ...
    def __setstate__(self, state: str) -> None: ...
    def __reduce__(self) -> Tuple[Any, Tuple[str]]: ...
    def __copy__(self) -> Model: ...
    def __deepcopy__(self, memo: Any) -> Model: ...

@final
class Imitation:
    @property
    def recognition(self) -> Recognition: ...
    @property
    def label(self) -> str: ...
    @property
    def pb(self) -> _F64: ...
    @property
    def start(self) -> Tuple[float, float, float]: ...
    @property
    def plan(self) -> _F64: ...
    @property
    def walked(self) -> _F64: ...
    @property
    def mean_dist(self) -> float: ...
    @property
    def end_error(self) -> float: ...
    @property
    def length_ratio(self) -> float: ...
    @staticmethod
    def _from_state(
        state: Tuple[
            Tuple[Any, ...],
            List[float],
            str,
            Tuple[float, float, float],
            List[float],
            List[float],
            Tuple[float, float, float],
        ],
    ) -> Imitation: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Any]]: ...

@final
class CourseFit:
    @property
    def label(self) -> str: ...
    @property
    def pbs(self) -> _F64: ...
    @property
    def rmse(self) -> float: ...
    @property
    def label_rmse(self) -> float: ...
    @staticmethod
    def _from_state(state: Tuple[str, float, List[List[float]], float]) -> CourseFit: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Any]]: ...

@final
class Classification:
    @property
    def label(self) -> str: ...
    @property
    def confidence(self) -> Dict[str, float]: ...
    @property
    def pb(self) -> _F64: ...
    @property
    def error(self) -> float: ...
    @staticmethod
    def _from_state(state: Tuple[str, List[float], List[float], float, List[str]]) -> Classification: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Any]]: ...

@final
class Recognition:
    def to_bag(self, path: _Path, *, walk: Optional[Trajectory] = None) -> None: ...
    @property
    def pb(self) -> _F64: ...
    @property
    def prediction(self) -> _F64: ...
    @property
    def xy(self) -> _F64: ...
    @property
    def t(self) -> Optional[_F64]: ...
    @property
    def labels(self) -> List[str]: ...
    @property
    def label(self) -> str: ...
    @property
    def distance(self) -> _F64: ...
    @property
    def confidence(self) -> Dict[str, float]: ...
    @property
    def confidences(self) -> _F64: ...
    def __len__(self) -> int: ...
    @staticmethod
    def _from_state(
        state: Tuple[
            int,
            List[float],
            int,
            List[float],
            List[int],
            List[float],
            List[float],
            List[str],
            List[float],
            Optional[List[float]],
        ],
    ) -> Recognition: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Any]]: ...

@final
class Step:
    @property
    def prediction(self) -> _F64: ...
    @property
    def pb(self) -> _F64: ...
    @property
    def label(self) -> str: ...
    @property
    def distance(self) -> float: ...
    @property
    def confidence(self) -> Dict[str, float]: ...
    @staticmethod
    def _from_state(
        state: Tuple[List[float], List[float], int, float, List[float], List[str]],
    ) -> Step: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Any]]: ...

@final
class Recogniser:
    def push(self, obs: ArrayLike) -> Step: ...
    def forecast(self, horizon: int = 30) -> _F64: ...
    @property
    def observations(self) -> int: ...
    @property
    def pb(self) -> _F64: ...
    @property
    def labels(self) -> List[str]: ...
    def reset(self) -> None: ...
    @staticmethod
    def _from_state(
        state: Tuple[
            str, Optional[int], Optional[float], Optional[List[float]], Optional[str], List[float]
        ],
    ) -> Recogniser: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Any]]: ...
