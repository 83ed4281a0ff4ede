"""Type stubs of the Rust extension module (use the wrappers in ``a1jump`` instead)."""

import numpy as np
import numpy.typing as npt

OBSERVATION_DIM: int
ACTION_DIM: int
STATE_DIM: int
HISTORY_LEN: int
NOISE_PRESETS: list[str]
LIMIT_MODES: list[str]
__version__: str

class SimulationError(RuntimeError):
    """The MuJoCo simulation failed for a reason other than an instability."""

def state_fields() -> list[tuple[str, int, float]]:
    """The observation layout of one state: ``(name, length, scale)`` per field, in order."""

def apply_limits(
    tau: npt.NDArray[np.float64],
    qdot: npt.NDArray[np.float64],
    mode: str = "voltage-and-power",
    params: str | None = None,
    params_json: str | None = None,
) -> npt.NDArray[np.float64]: ...

def solve_jump_json(
    x_m: float,
    z_m: float,
    settings_json: str | None = None,
    save_path: str | None = None,
    robot: str | None = None,
) -> str: ...

def record_gap_log(path: str, effects: str = "", settings_json: str | None = None) -> int: ...
def analyze_gap_json(
    path: str,
    settings_json: str | None = None,
    report_dir: str | None = None,
    skip_corrupt_rows: bool = False,
) -> str: ...

class RustJumpEnv:
    def __init__(
        self,
        *,
        settings_json: str | None = None,
        noise: str | None = None,
        limit_mode: str | None = None,
        plant_limits: str | None = None,
        hold_seconds: float = 1.0,
        trajectories: list[str] | None = None,
        max_violation: float = 1e-5,
        reference_index: int | None = None,
        robot: str | None = None,
    ) -> None: ...
    def reset(self, seed: int) -> npt.NDArray[np.float64]: ...
    def step(
        self, action: npt.NDArray[np.float64]
    ) -> tuple[npt.NDArray[np.float64], float, bool, bool]: ...
    def render(self, width: int = 480, height: int = 320) -> npt.NDArray[np.uint8]:
        """The current state drawn from the side: ``(height, width, 3)`` uint8 RGB.

        Raises RuntimeError before the first ``reset``, ValueError for a zero size."""
    def last_report_json(self) -> str | None: ...
    def settings_json(self) -> str: ...
    def reference_names(self) -> list[str]: ...
    def rust_benchmark(self, steps: int, seed: int) -> tuple[int, int, float]: ...

class RustJumpVecEnv:
    def __init__(
        self,
        num_envs: int,
        *,
        threads: int | None = None,
        settings_json: str | None = None,
        noise: str | None = None,
        limit_mode: str | None = None,
        plant_limits: str | None = None,
        hold_seconds: float = 1.0,
        trajectories: list[str] | None = None,
        max_violation: float = 1e-5,
        reference_index: int | None = None,
        robot: str | None = None,
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def threads(self) -> int: ...
    def reset(self, seeds: list[int]) -> npt.NDArray[np.float64]: ...
    def step(
        self, actions: npt.NDArray[np.float64]
    ) -> tuple[
        npt.NDArray[np.float64],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        list[str | None],
    ]: ...
