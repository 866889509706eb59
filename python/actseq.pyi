"""Type stubs of the actseq extension module (python/src/*.cpp): what each function takes and returns."""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str
ACTIONS: Tuple[str, str, str, str, str]  # ("c", "tl", "tr", "ll", "lr"): label values 0..4
NO_ACTION: int  # -1: a step without an action
TURNS: Tuple[str, str, str, str]  # ("none", "left", "right", "uturn"): Map.turn values 0..3

PathLike = Union[str, os.PathLike]

# --- errors: the command line's exit codes (README's table) ---

class Error(Exception):
    exit_code: int  # 1: a check failed

class ConfigError(Error, ValueError): ...  # 2: bad usage, option or parameter
class InputError(Error, ValueError): ...  # 3: malformed input file or value
class MissingIdError(Error): ...  # 4: unknown id
class GeometryError(Error): ...  # 5: bad geometry
class IoError(Error, OSError): ...  # 6: file system
class ExternalError(Error): ...  # 7: external engine
class InternalError(Error): ...  # 10: a bug

# --- maps ---

class Map:
    """A lane graph, immutable; per-lane arrays are read-only, lists of lanes compressed rows (offsets [lanes + 1])."""

    format: str  # "sumo_net", "argoverse1", "argoverse2"
    city: str
    summary: Dict[str, Any]  # actseq map info --json's keys
    ids: List[str]
    turn: npt.NDArray[np.uint8]  # index into TURNS
    in_intersection: npt.NDArray[np.bool_]
    has_traffic_control: npt.NDArray[np.bool_]
    width_m: npt.NDArray[np.float64]
    length_m: npt.NDArray[np.float64]
    successor_offsets: npt.NDArray[np.int64]
    successors: npt.NDArray[np.int32]
    predecessor_offsets: npt.NDArray[np.int64]
    predecessors: npt.NDArray[np.int32]
    left_neighbour: npt.NDArray[np.int32]  # -1: none
    right_neighbour: npt.NDArray[np.int32]  # -1: none
    centerline_offsets: npt.NDArray[np.int64]
    centerline_points: npt.NDArray[np.float64]  # [points, 2]
    def __len__(self) -> int: ...
    def find(self, lane_id: str) -> Optional[int]: ...
    def centerline(self, lane: int) -> npt.NDArray[np.float64]:  # [points, 2], a view into the map
        ...

def read_map(path: PathLike) -> Map: ...

# --- the labeler ---

class TrackColumns(TypedDict, total=False):
    track_id: Sequence[Union[str, int]]  # one row per sample
    t: npt.ArrayLike  # seconds
    x: npt.ArrayLike  # metres
    y: npt.ArrayLike
    object_type: Sequence[str]  # "AGENT", "AV", "OTHERS"

class TrackLabels(TypedDict):
    track_id: str
    object_type: str
    labelable: bool
    reason: Optional[str]  # the category ("off the map", "too short", ...)
    reason_detail: Optional[str]
    ordered: List[str]  # ["c", "ll", "c"]
    map_cut: Optional[Dict[str, Any]]
    t: npt.NDArray[np.float64]
    x: npt.NDArray[np.float64]
    y: npt.NDArray[np.float64]
    vx: npt.NDArray[np.float64]
    vy: npt.NDArray[np.float64]
    lane: npt.NDArray[np.int32]  # lane index, -1 none
    lane_id: List[str]  # "" none
    action: npt.NDArray[np.int8]  # index into ACTIONS, -1 none
    confidence: npt.NDArray[np.float64]

def label(
    map: Union[Map, PathLike],
    tracks: Union[PathLike, TrackColumns],
    *,
    agents: str = "focal",
    config: Union[None, Dict[str, Any], PathLike] = None,
    overrides: Sequence[str] = (),
    threads: int = 0,
) -> List[TrackLabels]: ...

# --- datasets ---

# None: the paper's raster; a dict of its fields; a model config, actseq model folder or TorchScript model folder
RasterArg = Union[None, Dict[str, Any], PathLike]

class Dataset:
    """dataset[i]: raster float32 [frames, layers, H, W], labels int64 [30], truth int64 [30] (SUMO truth; all NO_ACTION
    where has_truth is False), has_truth, metadata."""

    path: str
    split: str
    rotation_deg: float
    splits: List[str]
    raster_spec: Dict[str, Any]
    channels: List[str]
    shape: Tuple[int, int, int, int]
    content_hash: int
    def __init__(self, path: PathLike, split: str = "train", raster: RasterArg = None,
                 rotation_deg: float = 0.0) -> None: ...
    def __len__(self) -> int: ...
    def __getitem__(self, index: int) -> Dict[str, Any]: ...
    def sample(self, index: int) -> Dict[str, Any]: ...
    def raster(self, index: int, rotation_deg: Optional[float] = None) -> npt.NDArray[np.float32]: ...
    def sampling_weights(self, plain: float = 1.0, turn: float = 3.0,
                         lane_change: float = 10.0) -> npt.NDArray[np.float64]: ...

# --- metrics (probabilities float [samples, steps, 5], truth int [samples, steps]) ---

def average_precision(scores: npt.ArrayLike, positive: npt.ArrayLike) -> Optional[float]: ...
def class_ap(probabilities: npt.ArrayLike, truth: npt.ArrayLike) -> Dict[str, Optional[float]]: ...
def mean_ap(probabilities: npt.ArrayLike, truth: npt.ArrayLike) -> Optional[float]: ...
def ece(probabilities: npt.ArrayLike, truth: npt.ArrayLike) -> Dict[str, float]: ...
def top_n_accuracy(probabilities: npt.ArrayLike, truth: npt.ArrayLike, max_actions: int = 2) -> Dict[str, Any]: ...
def evaluate(probabilities: npt.ArrayLike, truth: npt.ArrayLike) -> Dict[str, Any]: ...
def most_likely_sequences(probabilities: npt.ArrayLike, count: int = 3,
                          max_actions: int = 2) -> List[Dict[str, Any]]: ...
def read_predictions(path: PathLike) -> Dict[str, Any]: ...
def write_predictions(path: PathLike, probabilities: npt.ArrayLike, *, dataset_hash: int, split: str, source: str,
                      positions: Optional[npt.ArrayLike] = None) -> None: ...
