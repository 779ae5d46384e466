"""The native module (Rust, PyO3). Use the package ``tsfuzzy``; these are
its building blocks."""

import os
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class TsfuzzyError(ValueError):
    """An invalid scenario, sweep or argument; the message names the key,
    as the CLI's does."""

class Scenario:
    """One closed-loop scenario (a scenario TOML file's contents)."""

    @staticmethod
    def from_toml(path_or_text: Union[str, "os.PathLike[str]"]) -> "Scenario":
        """From a TOML file's path, or TOML text."""
    @staticmethod
    def from_dict(d: Mapping[str, Any]) -> "Scenario":
        """From a dict with the scenario file's keys (NumPy arrays and numbers
        are taken as lists and numbers; a NaN is refused by the key's check)."""
    @staticmethod
    def paper() -> "Scenario":
        """The built-in paper scenario (Chen & Yu's flexible joint)."""
    def to_dict(self) -> Dict[str, Any]:
        """The scenario as a dict, its defaults filled in (but the keys whose
        default means "not used" or "as the set-up derives it", as in a run
        folder's scenario.toml: docs/format.md)."""
    def to_toml(self) -> str:
        """The scenario as TOML text."""
    def replace(self, **changes: Any) -> "Scenario":
        """A copy with dotted keys set, the keys of sweep axes:
        ``s.replace(**{"controller.poles": [-4.0] * 4, "plant.z0[0]": 0.5})``."""
    @property
    def name(self) -> str: ...
    def __eq__(self, other: object) -> bool: ...

class RunOutput:
    """A run kept in memory (wrapped by ``tsfuzzy.Result``)."""

    @property
    def columns(self) -> List[str]: ...
    @property
    def scenario(self) -> Scenario: ...
    def values(self) -> npt.NDArray[np.float64]:
        """The rows flattened row-major."""
    def summary_json(self) -> str: ...
    def report_html(self) -> str: ...

class Controller:
    """The scenario's discrete controller in f64 (the one the C API steps):
    ``step(z)`` returns ``u`` and advances the estimates over ``dt``. A
    scenario with a ``[reference]``, another ``controller.kind`` or
    ``controller_precision = "f32"`` is refused (``TsfuzzyError`` naming
    the key): this controller regulates, in f64."""

    def __init__(self, scenario: Scenario, dt: Optional[float] = None) -> None: ...
    def step(self, z: Sequence[float]) -> float:
        """``u_k`` from the measured ``z`` (n values), then the estimates
        advanced over ``dt``. A ``z`` of another length or with a NaN or
        infinite value raises ``TsfuzzyError``; so does a step that makes
        ``u`` or an estimate non-finite, with the estimates kept as they
        were before it (as the C API's ``tsfuzzy_step``)."""
    @property
    def theta(self) -> npt.NDArray[np.float64]:
        """The estimates ``[z_hat | a_hat | b_hat (| c_hat)]``."""
    @property
    def dt(self) -> float: ...
    def config(self) -> Dict[str, Any]:
        """The numbers of the C API's ``TsfuzzyConfig`` for this controller
        (the robust laws and affine consequents included; lists the scheme
        does not use are None), and the premises' ``shapes``, ``widths`` and
        ``slopes``, which the C configuration lacks."""

def run(scenario: Scenario, progress: Optional[Callable[[int, int], None]] = None) -> RunOutput: ...
def check(scenario: Scenario) -> Tuple[str, str, bool]: ...
def compare(scenario: Scenario) -> Tuple[List[Tuple[str, str, str]], List[Tuple[str, str]], List[str]]: ...
def sweep(
    sweep: Union[str, "os.PathLike[str]", Mapping[str, Any]],
    out: Union[str, "os.PathLike[str]"],
    base_dir: Union[str, "os.PathLike[str]"],
    json: bool = False,
    shard: Tuple[int, int] = (0, 1),
    threads: Optional[int] = None,
    resume: bool = False,
    force: bool = False,
) -> Tuple[List[str], List[List[str]]]: ...
def merge(dirs: Sequence[Union[str, "os.PathLike[str]"]], out: Union[str, "os.PathLike[str]"], force: bool = False) -> int: ...
def read_table(path: Union[str, "os.PathLike[str]"]) -> Tuple[List[str], List[List[str]]]: ...
