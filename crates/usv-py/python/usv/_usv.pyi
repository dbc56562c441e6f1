"""Type stubs of the compiled extension `usv._usv` (re-exported by `usv`)."""

from collections.abc import Callable, Iterator, Mapping, Sequence
from os import PathLike
from typing import Any, Literal, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "UsvError",
    "InvalidInputError",
    "FileFormatError",
    "NoPathError",
    "BudgetExhaustedError",
    "Sweep",
    "_read_sweep_table",
    "Vessel",
    "LatticeSpec",
    "generate_primitives",
    "Primitive",
    "PrimitiveSet",
    "Map",
    "Path",
    "Planner",
    "FollowRun",
    "sail",
    "SbplProblem",
    "ApfPath",
    "apf",
    "depth_costs",
    "encounters",
    "Traffic",
    "TrafficSummary",
    "TargetSeen",
]

__version__: str

# Private aliases: they do not exist at runtime (stubtest flags public ones).
_StrPath = str | PathLike[str]
#: A pose: (x_m, y_m, heading_rad) or (x_m, y_m, heading_rad, speed_m_s), map frame.
_PoseLike = Sequence[float]
#: Wind or current: (speed_m_s, direction_deg), compass degrees (clockwise from north, the
#: map's y axis); the wind blows *from* its direction, the current flows *towards* it.
_SpeedDirection = tuple[float, float]
#: Traffic as `Planner.plan(traffic=...)` takes it.
_TrafficLike = (
    Traffic | Sequence[Mapping[str, Any]] | Mapping[str, Any] | npt.NDArray[np.float64]
)

class UsvError(Exception):
    """Base class of every error the engine raises."""

class InvalidInputError(UsvError):
    """A value, setting or pose that cannot be used (e.g. a start in collision)."""

class FileFormatError(UsvError):
    """A file that cannot be read or written (missing, truncated, malformed)."""

class NoPathError(UsvError):
    """The search exhausted every reachable state without reaching the goal."""

    expansions: int

class BudgetExhaustedError(UsvError):
    """The time or expansion budget ran out before any path was found."""

    expansions: int

@final
class Vessel:
    """A vessel's 6-DOF model parameters (Fossen), e.g. the R/V Gunnerus presets."""

    @staticmethod
    def presets() -> list[str]:
        """The names of the built-in presets."""
    @staticmethod
    def preset(name: str) -> Vessel:
        """A built-in preset by name (see `presets()`)."""
    @staticmethod
    def from_toml(path: _StrPath) -> Vessel:
        """Reads a vessel TOML file."""
    @staticmethod
    def from_toml_str(text: str) -> Vessel:
        """Parses a vessel TOML text."""
    def to_toml(self) -> str:
        """The vessel as TOML text (`from_toml_str` reads it back)."""
    @property
    def name(self) -> str:
        """The vessel's name."""
    @property
    def thruster_count(self) -> int:
        """The number of azimuth thrusters."""
    def simulate(
        self,
        duration_s: float,
        *,
        thrust_n: float | Sequence[float],
        azimuth_rad: float | Sequence[float] = ...,  # 0.0: every thruster straight aft
        dt_s: float = 0.01,
        record_every: int = 10,
        eta0: Sequence[float] | None = None,
        nu0: Sequence[float] | None = None,
        current_speed_m_s: float = 0.0,
        current_direction_rad: float = 0.0,
        wind_speed_m_s: float = 0.0,
        wind_direction_from_rad: float = 0.0,
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Simulates under a constant command; returns (t (N,), eta (N, 6) NED, nu (N, 6) BODY)."""
    def analyse(self) -> dict[str, Any]:
        """The model analysis (the same numbers as `usv analyse --json`)."""
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class LatticeSpec:
    """A lattice specification: resolution, headings, speeds, footprint, costs.

    Keywords are the TOML spec's fields (nested tables as dicts).
    """

    def __new__(cls, **fields: Any) -> LatticeSpec: ...
    @staticmethod
    def from_toml(path: _StrPath) -> LatticeSpec:
        """Reads and validates a spec TOML file."""
    @staticmethod
    def from_toml_str(text: str) -> LatticeSpec:
        """Parses and validates a spec TOML text."""
    def to_toml(self) -> str:
        """The spec as TOML text."""
    def to_dict(self) -> dict[str, Any]:
        """The spec as nested dicts (the keywords `LatticeSpec(**d)` takes)."""
    def check(self, vessel: Vessel | _StrPath | None = None) -> list[dict[str, Any]]:
        """Checks every speed level's limits against a vessel's model.

        One dict per level and limit: `level`, `speed_m_s`, `limit` ("speed", "turn_rate",
        "curvature", "curvature_rate", "accel"), `field`, `spec`, `model`, `ratio` and
        `exceeds`. `vessel`: a `Vessel`, a preset name or a TOML file; default: the vessel
        the spec's `limits` names, else the calibrated Gunnerus.
        """
    @property
    def name(self) -> str: ...
    @property
    def resolution_m(self) -> float: ...
    @property
    def heading_count(self) -> int: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

def generate_primitives(
    spec: LatticeSpec, progress: Callable[[int, int], object] | None = None
) -> PrimitiveSet:
    """Generates the spec's control set by trajectory optimisation (parallel, deterministic).

    `progress(done, total)` is called as connections finish.
    """

@final
class Primitive:
    """One motion primitive of a set."""

    @property
    def index(self) -> int: ...
    @property
    def start(self) -> tuple[int, int, int]:
        """(heading, curvature, speed) indices of the start state."""
    @property
    def end(self) -> tuple[int, int, int, int, int]:
        """(dx_cells, dy_cells, heading, curvature, speed) of the end state."""
    @property
    def length_m(self) -> float: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def cost(self) -> float: ...
    @property
    def poses(self) -> npt.NDArray[np.float64]:
        """(N, 6) samples [x, y, heading, curvature, speed, t] from the start cell."""
    @property
    def swath(self) -> npt.NDArray[np.int32]:
        """(M, 2) cells [dx, dy] that the footprint touches, relative to the start cell."""
    @property
    def curvature_knots(self) -> npt.NDArray[np.float64]:
        """Curvature (1/m) at equally spaced knots along the arc length (empty if unknown)."""

@final
class PrimitiveSet:
    """A lattice spec and its motion primitives."""

    @staticmethod
    def load(
        path: _StrPath, spec: LatticeSpec | None = None, max_memory_mib: int | None = None
    ) -> PrimitiveSet:
        """Reads .usvp, SBPL .mprim or Nav2 .json by extension (foreign files borrow `spec`'s
        footprint); `max_memory_mib` refuses a set larger decoded (`BudgetExhaustedError`).
        Runs without the GIL; Ctrl-C stops it with `KeyboardInterrupt`."""
    @staticmethod
    def from_mprim(path: _StrPath, spec: LatticeSpec | None = None) -> PrimitiveSet:
        """Reads an SBPL .mprim file."""
    @staticmethod
    def from_nav2_json(path: _StrPath, spec: LatticeSpec | None = None) -> PrimitiveSet:
        """Reads a Nav2 Smac lattice-planner JSON file."""
    @staticmethod
    def from_bytes(data: bytes) -> PrimitiveSet:
        """Reads .usvp bytes."""
    def to_bytes(self) -> bytes:
        """The set as .usvp bytes (deterministic)."""
    def save(self, path: _StrPath, overwrite: bool = False) -> None:
        """Writes .usvp or .mprim by extension; refuses an existing file unless `overwrite`."""
    def to_mprim(self, path: _StrPath, overwrite: bool = False) -> None:
        """Writes an SBPL .mprim file; refuses an existing file unless `overwrite`."""
    @property
    def spec(self) -> LatticeSpec: ...
    def __len__(self) -> int: ...
    def __getitem__(self, index: int, /) -> Primitive: ...
    def __iter__(self) -> Iterator[Primitive]: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class Map:
    """An occupancy map: x east, y north, origin at the lower-left corner (as ROS).

    Arrays are indexed [row, col] with row 0 at the top (north), as in the image file.
    """

    @staticmethod
    def from_yaml(
        path: _StrPath, unknown_is_occupied: bool = True, max_memory_mib: int | None = None
    ) -> Map:
        """Reads a ROS map_server YAML and its PGM/PNG image; `max_memory_mib` refuses a map
        larger decoded (from the image header, `BudgetExhaustedError`). The GIL is released
        and Ctrl-C stops the reading (`KeyboardInterrupt`)."""
    @staticmethod
    def from_image(
        path: _StrPath,
        resolution: float,
        origin: Sequence[float] = ...,  # (0.0, 0.0, 0.0)
        unknown_is_occupied: bool = True,
        max_memory_mib: int | None = None,
    ) -> Map:
        """Reads a plain PNG/PGM (dark = occupied) with the given cell size and origin (x, y, yaw).
        The GIL is released and Ctrl-C stops the reading (`KeyboardInterrupt`)."""
    @staticmethod
    def from_array(
        cells: npt.NDArray[np.bool_] | npt.NDArray[np.uint8],
        resolution: float,
        origin: Sequence[float] = ...,  # (0.0, 0.0, 0.0)
        unknown_is_occupied: bool = True,
        semantics: Literal["occupancy", "costs"] = "occupancy",
    ) -> Map:
        """From a 2D array: bool (True = occupied), or uint8 read as `semantics` says:
        "occupancy" (0 free, 255 unknown, else occupied) or "costs" (Nav2 costs: 0..252
        traversable at that cost, 253 inscribed, 254 lethal, 255 unknown). Built without
        the GIL once copied, interruptible by Ctrl-C."""
    def to_array(self) -> npt.NDArray[np.uint8]:
        """(height, width) uint8: 0 free, 100 occupied, 255 unknown."""
    def costs(self) -> npt.NDArray[np.uint8]:
        """(height, width) uint8 Nav2 costs: 0..252 traversable at that cost, 253 inscribed,
        254 lethal, 255 unknown (a map without a cost layer: 0, 254, 255)."""
    @property
    def is_graded(self) -> bool:
        """Whether some cell the planner may enter costs more than 0 (edges are then priced by
        cell cost)."""
    def inflate_costs(
        self,
        inscribed_radius_m: float,
        inflation_radius_m: float,
        cost_scaling_factor: float = 10.0,
    ) -> Map:
        """A copy whose cost layer holds Nav2's inflation: 253 within `inscribed_radius_m` of an
        obstacle cell centre, 252·exp(−k·(d − inscribed_radius_m)) out to
        `inflation_radius_m` (k = `cost_scaling_factor`), each cell keeping the larger of its
        own cost and the inflation's."""
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def resolution(self) -> float: ...
    @property
    def origin(self) -> tuple[float, float, float]:
        """(x_m, y_m, yaw_rad) of the lower-left corner."""
    @property
    def crs(self) -> str | None:
        """The projected CRS of the map frame (`"EPSG:<code>"`), or None."""
    @property
    def crs_offset(self) -> tuple[float, float] | None:
        """(easting_m, northing_m) of the map frame's (0, 0) in the CRS, or None."""
    def with_crs(
        self, crs: str | None, offset_m: tuple[float, float] = ...  # (0.0, 0.0)
    ) -> Map:
        """A copy tied to a projected CRS in metres (`"EPSG:<code>"`): map-frame (x, y) is
        (easting − offset_m[0], northing − offset_m[1]); `crs=None` unties it. Saved with
        the map YAML (`crs`, `crs_offset`)."""
    def to_map_xy(self, lat_deg: float, lon_deg: float) -> tuple[float, float]:
        """The map-frame point (x_m, y_m) of a latitude and longitude (degrees, WGS 84), on a
        map with a CRS."""
    def to_lat_lon(self, x_m: float, y_m: float) -> tuple[float, float]:
        """The (lat_deg, lon_deg) (WGS 84) of a map-frame point, on a map with a CRS."""
    def to_map_pose(
        self, lat_deg: float, lon_deg: float, course_deg: float, speed_m_s: float = 0.0
    ) -> tuple[float, float, float, float]:
        """A start or goal for `Planner.plan` from a position on the Earth: (x_m, y_m,
        heading_rad, speed_m_s), the course (degrees clockwise from true north) turned into
        a map-frame heading with the grid convergence."""
    @property
    def unknown_is_occupied(self) -> bool: ...
    def is_free(self, x_m: float, y_m: float) -> bool:
        """Whether the point lies in a free cell of the map."""
    def inflate(self, margin_m: float) -> Map:
        """A copy with every obstacle grown by `margin_m` (Euclidean)."""
    def inflate_clearance(self, margin_m: float) -> Map:
        """A copy with every cell blocked whose square comes within `margin_m` of an obstacle
        cell's square: what `Planner(..., safety_margin_m=m)` plans on, so that a footprint in
        free cells keeps at least `m` from every obstacle."""
    def distance_field(self) -> npt.NDArray[np.float32]:
        """(height, width) exact Euclidean distance (m) from each cell to the nearest obstacle."""
    def save_yaml(self, path: _StrPath, overwrite: bool = False) -> None:
        """Writes a ROS map_server YAML and its PNG beside it (and, for a map with a cost
        layer, its costs as STEM.cost.png)."""
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class Path:
    """A planned path in the map frame."""

    @property
    def traffic(self) -> TrafficSummary | None:
        """A plan among traffic: the targets it saw, its least separation and the time it
        waited; None for a static plan."""
    @property
    def poses(self) -> npt.NDArray[np.float64]:
        """(N, 6) float64 [x_m, y_m, heading_rad, curvature_1_m, speed_m_s, t_s]."""
    @property
    def primitives(self) -> list[int]:
        """The primitive index of each step (2**32 - 1: the straight braking fallback of a
        plan among traffic, no primitive of the set)."""
    @property
    def cost(self) -> float: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def length_m(self) -> float: ...
    @property
    def expansions(self) -> int: ...
    @property
    def planning_time_s(self) -> float: ...
    @property
    def epsilon_bound(self) -> float:
        """cost ≤ epsilon_bound × the optimal lattice cost."""
    @property
    def states_stored(self) -> int: ...
    @property
    def start_snap_m(self) -> tuple[float, float]: ...
    @property
    def goal_snap_m(self) -> tuple[float, float]: ...
    def to_json(self, path: _StrPath | None = None, overwrite: bool = False) -> str:
        """The report `usv plan --json` writes; also written to `path` if given."""
    def to_mcap(self, path: _StrPath, overwrite: bool = False) -> None:
        """Writes a Foxglove MCAP (map grid, path poses, footprints)."""
    def to_svg(self, path: _StrPath, overwrite: bool = False) -> None:
        """Writes an SVG picture of the map, path, footprints, start and goal."""
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class Planner:
    """A map and a primitive set, ready to plan on (goal heuristics are cached for replanning)."""

    def __new__(
        cls,
        map: Map,
        primitives: PrimitiveSet,
        *,
        safety_margin_m: float = 0.0,
        sbpl_cost_t45_s: float | None = None,
        cost_weight: float = 2.0,
        cost_shape: Literal["linear", "quadratic"] = "linear",
        nav2_cost: bool = False,
        non_straight_penalty: float | None = None,
        change_penalty: float | None = None,
        reverse_penalty: float | None = None,
        rotation_penalty: float | None = None,
        retrospective_penalty: float | None = None,
    ) -> Planner:
        """Prepares planning (distance field, lattice index) without the GIL; Ctrl-C stops
        it with `KeyboardInterrupt`.

        `nav2_cost=True` prices edges with Nav2's Smac lattice rule (as `usv plan
        --nav2-cost`) for an (x, y, θ) set such as a Nav2 lattice `.json`: `cost_weight` is
        its `cost_penalty`, `cost_shape="quadratic"` its quadratic form, and the penalties
        default to Nav2's (1.05, 0.05, 2.0, 5.0, 0.015); a penalty without `nav2_cost=True`
        is an `InvalidInputError` naming it. The plan is the optimum of Nav2's cost."""
    @property
    def map(self) -> Map:
        """The (inflated) map planned on."""
    @property
    def primitives(self) -> PrimitiveSet: ...
    def plan(
        self,
        start: _PoseLike,
        goal: _PoseLike,
        *,
        epsilon: float = 1.0,
        anytime: bool = False,
        time_limit: float | None = None,
        max_expansions: int | None = None,
        max_states: int | None = None,
        max_memory_mib: int | None = None,
        goal_tolerance_m: float | None = None,
        goal_heading_tolerance_rad: float = 0.0,
        traffic: _TrafficLike | None = None,
        traffic_start_time_s: float = 0.0,
    ) -> Path:
        """Plans from `start` to `goal` (map frame; headings in radians, speeds in m/s).
        `time_limit` (s) stops the search, the goal heuristic's set-up included, within a
        few milliseconds; `max_expansions` and `max_states` (stored states, which bound its
        memory) stop it deterministically, as `max_memory_mib` does before the search could
        hold more than that many MiB (states, index, OPEN and the 2D heuristic). ARA*
        (`anytime=True`) returns its best path so far when a budget runs out; otherwise
        `BudgetExhaustedError`.

        `traffic` (a `Traffic`, a list of target dicts, a dict with `targets`, or an (N, 6)
        array, see `Traffic.from_array`): plan among these vessels in space and time, the
        start at `traffic_start_time_s` on their clock, as `usv plan --traffic` does (no
        time limit, epsilon 1 and no anytime there: `InvalidInputError`); the path's
        `traffic` says what it saw. The GIL is released."""
    def plan_many(
        self,
        queries: Sequence[tuple[_PoseLike, _PoseLike]],
        *,
        epsilon: float = 1.0,
        anytime: bool = False,
        time_limit: float | None = None,
        max_expansions: int | None = None,
        max_states: int | None = None,
        max_memory_mib: int | None = None,
        goal_tolerance_m: float | None = None,
        goal_heading_tolerance_rad: float = 0.0,
        traffic: _TrafficLike | None = None,
        traffic_start_time_s: float = 0.0,
    ) -> list[Path | UsvError]:
        """Plans every (start, goal) pair in parallel; results in order, a failure as its exception.
        With `traffic` (as for `plan`), every pair is planned among the same targets, its
        start at `traffic_start_time_s` on their clock."""
    def follow(
        self,
        path: Path,
        *,
        vessel: Vessel | str = ...,  # "gunnerus"
        controller: str = "alos",
        wind: _SpeedDirection | None = None,
        current: _SpeedDirection | None = None,
        replan_cross_track_m: float | None = None,
        map_changes: Sequence[tuple[float, Map]] | None = None,
        replan_time_limit: float | None = None,
        dt_s: float = 0.01,
        record_interval_s: float = 0.1,
        arrival_radius_m: float = 3.0,
        time_limit_factor: float = 2.0,
        clearance_range_m: float = 50.0,
        replan_period_s: float | None = None,
        traffic: _TrafficLike | None = None,
        traffic_start_time_s: float | None = None,
    ) -> FollowRun:
        """Sails `path` (planned by this planner) on the planner's map as given (not
        inflated), with the footprint as the hull and the footprint's plus the safety margin
        as the corridor; replans with this planner when asked.

        `vessel`: a `Vessel` or a preset name. `controller`: "alos" (line of sight with
        the adaptive drift estimate), "ilos" (integral LOS), "alos-current" (the drift
        learnt as a current in NED), "trolley-pid" (the thesis' follower scaled to
        the hull) or "trolley-pid-thesis" (its own gains). `wind`, `current`:
        (speed_m_s, direction_deg), compass degrees; the wind blows from, the current
        towards its direction. Replanning (from where the vessel will be 5 s ahead) when
        |cross-track error| exceeds `replan_cross_track_m`, and at each `(t_s, map)` of
        `map_changes` (the map from then on, not inflated; clearances are measured on it);
        each replan's search is limited to `replan_time_limit` seconds.
        The run steps every `dt_s`, records every `record_interval_s`, has arrived within
        `arrival_radius_m` of the path's end, and stops after `time_limit_factor` × the
        planned duration + 60 s. The GIL is released while it runs.

        `replan_period_s`: replan every this many seconds too (stitched onto the plan in
        force while the vessel tracks it). Among traffic — `traffic` (as for `plan`, with
        `traffic_start_time_s`), or by default the targets the path was planned among — the
        targets move as given, every replan (each `replan_period_s`, default 5 s) plans among
        their prediction from their state then, and the run's `encounter` holds the
        measures against them, as `usv plan --traffic --follow` does.
        """

@final
class FollowRun:
    """A closed-loop run: what the vessel sailed, against which plans, and its measures.

    Arrays have one row per recorded sample (N = `len(run)`), every `record_interval_s`
    plus the instant of arrival; positions and headings are in the map frame (x east,
    y north, headings counter-clockwise from east). Equal runs compare equal; a run pickles.
    """

    @property
    def arrived(self) -> bool:
        """The vessel reached the path's end (within the arrival radius)."""
    @property
    def arrival_time_s(self) -> float | None:
        """When it arrived (s from the start), or None."""
    @property
    def planned_arrival_s(self) -> float:
        """When the plan said it would arrive (s): the last plan's start plus its duration."""
    @property
    def arrival_error(self) -> float | None:
        """(arrival − planned) / planned, or None if it did not arrive."""
    @property
    def cross_track_rms_m(self) -> float:
        """Root mean square of the cross-track error (m)."""
    @property
    def cross_track_max_m(self) -> float:
        """Largest |cross-track error| (m)."""
    @property
    def heading_error_rms_rad(self) -> float:
        """Root mean square of heading − path direction while sailing (rad)."""
    @property
    def heading_error_max_rad(self) -> float:
        """Largest |heading − path direction| while sailing (rad)."""
    @property
    def min_clearance_m(self) -> float:
        """Smallest distance between the hull and an obstacle (m; capped at the clearance range)."""
    @property
    def collisions(self) -> int:
        """How many times the hull touched an obstacle (contacts, not samples)."""
    @property
    def margin_m(self) -> float:
        """The corridor the plan kept clear on each side of the path (m)."""
    @property
    def left_margin(self) -> bool:
        """The largest cross-track error exceeded the margin."""
    @property
    def saturation_fraction(self) -> float:
        """Fraction of control steps with a thruster at a limit."""
    @property
    def sailed_length_m(self) -> float:
        """Distance sailed over ground (m)."""
    @property
    def replans(self) -> int:
        """Replans done."""
    @property
    def simulated_s(self) -> float:
        """Simulated time (s)."""
    @property
    def wall_time_s(self) -> float:
        """Wall time of the run (s)."""
    @property
    def verdict(self) -> Literal["collided", "left_margin", "not_arrived", "sound"]:
        """The worst that applies: "collided", "left_margin", "not_arrived" or "sound"."""
    @property
    def metrics(self) -> dict[str, Any]:
        """Every measure as a dict (the attributes above, without the verdict)."""
    @property
    def encounter(self) -> dict[str, Any] | None:
        """A run among traffic: the measures against the targets' true motion
        (`collisions` with targets, `min_cpa_m`, `compliance_score`, `replans`, and per
        target in `metrics["targets"]` the closest approach, hull distance and any contact);
        None for a run without traffic."""
    @property
    def thrusters(self) -> list[str]:
        """The thrusters' names, in the order of `commands`' second axis."""
    @property
    def hull(self) -> npt.NDArray[np.float64]:
        """(M, 2) the hull outline in BODY axes (x forward, y to port; m)."""
    @property
    def t(self) -> npt.NDArray[np.float64]:
        """(N,) sample times (s), every `record_interval_s` (plus the instant of arrival)."""
    @property
    def trajectory(self) -> npt.NDArray[np.float64]:
        """(N, 6) float64 [t_s, x_m, y_m, heading_rad, speed_m_s, yaw_rate_rad_s] (map frame:
        heading and yaw rate counter-clockwise from east; speed over ground)."""
    @property
    def errors(self) -> npt.NDArray[np.float64]:
        """(N, 5) float64 [t_s, cross_track_m, along_track_m, heading_error_rad,
        guidance_error_rad]: cross-track positive to starboard of the path, along-track
        scheduled − actual (> 0: late), heading − path direction, the follower's own error
        (LOS angle or the trolley's β)."""
    @property
    def setpoints(self) -> npt.NDArray[np.float64]:
        """(N, 4) float64 [t_s, desired_heading_rad, desired_speed_m_s, crab_angle_rad]: what
        the follower asked (heading in the map frame) and the drift it compensated
        (positive to port)."""
    @property
    def commands(self) -> npt.NDArray[np.float64]:
        """(N, n_thrusters, 4) float64 [thrust_commanded_n, angle_commanded_rad, thrust_n,
        angle_rad] per sample and thruster (`thrusters` names them): commanded and actual
        thrust and azimuth (BODY axes, positive to starboard)."""
    @property
    def clearance(self) -> npt.NDArray[np.float64]:
        """(N,) float64 distance between the hull outline and the nearest obstacle (m; capped
        at the clearance range)."""
    @property
    def collision(self) -> npt.NDArray[np.bool_]:
        """(N,) bool: the hull touches an obstacle."""
    @property
    def saturated(self) -> npt.NDArray[np.bool_]:
        """(N,) bool: the follower asked more than a thruster could give."""
    @property
    def modes(self) -> list[Literal["sailing", "pivoting", "holding"]]:
        """The follower's mode at each sample: "sailing", "pivoting" or "holding"."""
    @property
    def plans(self) -> list[npt.NDArray[np.float64]]:
        """The first plan and every replan, in order: (M, 6) float64 [x_m, y_m, heading_rad,
        curvature_1_m, speed_m_s, t_s], `t_s` from the plan's own start (`plan_starts_s`)."""
    @property
    def plan_starts_s(self) -> list[float]:
        """When the vessel started following each plan (s from the run's start)."""
    @property
    def replan_events(self) -> list[dict[str, Any]]:
        """Every replanning attempt: dicts with `t_s`, `reason` ("cross_track",
        "map_changed" or "periodic"), `start` (x_m, y_m, heading_rad, speed_m_s; before snapping),
        `found`, `planned_duration_s` (None if not found) and `error` (None if found)."""
    def write(
        self,
        map: Map,
        *,
        json: str | PathLike[str] | None = None,
        csv: str | PathLike[str] | None = None,
        svg: str | PathLike[str] | None = None,
        mcap: str | PathLike[str] | None = None,
        overwrite: bool = False,
    ) -> None:
        """Writes the run's outputs, each optional: the report as JSON (what `usv follow
        --json` writes), the samples as CSV, an SVG of `map` with the plans, the sailed track
        and the cross-track error, and a Foxglove MCAP. Existing files are refused unless
        `overwrite`."""
    def __len__(self) -> int: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

def sail(
    map: Map,
    path: Path | npt.ArrayLike,
    *,
    hull: Sequence[Sequence[float]] | npt.ArrayLike | None = None,
    margin_m: float | None = None,
    vessel: Vessel | str = ...,  # "gunnerus"
    controller: str = "alos",
    wind: _SpeedDirection | None = None,
    current: _SpeedDirection | None = None,
    dt_s: float = 0.01,
    record_interval_s: float = 0.1,
    arrival_radius_m: float = 3.0,
    time_limit_factor: float = 2.0,
    clearance_range_m: float = 50.0,
) -> FollowRun:
    """Sails `path` on `map` (as given: pass the map the clearances are measured on)
    without a planner, so without replanning.

    `path`: a `Path`, or (N, 6) poses [x_m, y_m, heading_rad, curvature_1_m, speed_m_s,
    t_s]. `hull`: the outline in BODY axes (x forward, y to port; m), default a `Path`'s
    footprint (needed for an array). `margin_m`: the corridor kept clear on each side,
    default a `Path`'s footprint margin, else 2 m. The other settings as in
    `Planner.follow`. The GIL is released while it runs.
    """

@final
class SbplProblem:
    """An SBPL environment (`.cfg`) and its `.mprim`, read unchanged and set up to plan as SBPL
    plans: plan it with `Planner(p.map, p.primitives, sbpl_cost_t45_s=p.sbpl_cost_t45_s)
    .plan(p.start, p.goal, goal_tolerance_m=0.0)`."""

    @staticmethod
    def load(
        cfg: _StrPath,
        mprim: _StrPath,
        footprint: Sequence[tuple[float, float]] | None = None,
    ) -> SbplProblem:
        """`footprint`: SBPL's perimeter (x ahead, y to port; m), None for a point robot.
        Raises `FileFormatError` for a malformed or unsupported file. The GIL is released
        and Ctrl-C stops the reading (`KeyboardInterrupt`)."""
    @property
    def map(self) -> Map: ...
    @property
    def primitives(self) -> PrimitiveSet: ...
    @property
    def start(self) -> tuple[float, float, float, float]:
        """(x_m, y_m, heading_rad, speed_m_s) of the start cell's centre."""
    @property
    def goal(self) -> tuple[float, float, float, float]: ...
    @property
    def sbpl_cost_t45_s(self) -> float: ...

@final
class ApfPath:
    """A descent of the thesis' potential field: its points and how it ended."""

    @property
    def outcome(self) -> str:
        """"reached", "stuck" (a local minimum), "collided" or "out_of_steps"."""
    @property
    def reached(self) -> bool: ...
    @property
    def position(self) -> tuple[float, float] | None:
        """Where it got stuck (mean of the stuck window) or ran into something."""
    @property
    def off_map(self) -> bool:
        """It collided with the map's edge rather than an obstacle."""
    @property
    def points(self) -> npt.NDArray[np.float64]:
        """(N, 2) float64 [x_m, y_m], the start first."""
    @property
    def headings(self) -> npt.NDArray[np.float64]:
        """(N,) float64 headings (rad)."""
    @property
    def steps(self) -> int: ...
    @property
    def length_m(self) -> float: ...
    @property
    def planning_time_s(self) -> float: ...
    def __len__(self) -> int: ...

def depth_costs(
    depths_m: npt.NDArray[np.float64],
    draft_m: float,
    under_keel_clearance_m: float,
    depth_scale_m: float,
) -> npt.NDArray[np.uint8]:
    """(rows, cols) uint8 Nav2 costs of a (rows, cols) float64 array of depths (m, positive
    down; NaN unknown): 255 unknown, 254 where shallower than draft + under-keel clearance,
    else ⌈252 · (1 − margin / depth_scale_m)⌉ clamped to 0..=252."""

def apf(
    map: Map,
    start: Sequence[float],
    goal: Sequence[float],
    *,
    kappa_max_rad_m: float | None = None,
    step_m: float = 1.0,
    gain: float = 0.4,
    width_px: float = 14.4,
    metres_per_pixel: float = 1.0,
    goal_tolerance_m: float = 1.0,
    max_steps: int = 10000,
    stuck_window: int = 200,
    stuck_progress_m: float = 1.0,
    thesis_polygons: bool = False,
) -> ApfPath:
    """Descends the thesis' potential field on `map` from `start` to `goal` (map frame,
    (x_m, y_m[, heading_rad[, speed_m_s]])); bad input raises `InvalidInputError` as
    `Planner.plan` does. The GIL is released and Ctrl-C stops the descent
    (`KeyboardInterrupt`)."""

@final
class Sweep:
    """A sweep file expanded into jobs (one plan each; with `[follow]` each plan is sailed
    per vessel × controller × condition, a row each). Pickles as its bytes."""
    @staticmethod
    def load(path: PathLike[str] | str) -> Sweep:
        """Reads a sweep file and the maps and sets it names (relative to its folder). The
        GIL is released and Ctrl-C stops the loading (`KeyboardInterrupt`)."""
    @staticmethod
    def from_toml(text: str, base_dir: PathLike[str] | str | None = None) -> Sweep:
        """As `load`, from TOML text; files relative to `base_dir` (default: the current
        folder)."""
    @staticmethod
    def from_bytes(data: bytes) -> Sweep: ...
    def to_bytes(self) -> bytes:
        """The spec and every map, primitive set and vessel it read, as plain bytes."""
    @property
    def name(self) -> str: ...
    @property
    def job_count(self) -> int: ...
    @property
    def row_count(self) -> int: ...
    def columns(self) -> list[tuple[str, str, bool]]:
        """(name, type, deterministic) per column; type in str, f64, u64, bool."""
    def maps(self) -> list[tuple[str, int, int, float, tuple[float, float, float], bytes]]:
        """(name, width, height, resolution_m, origin, blocked cells) per map."""
    def run(self, jobs: Sequence[int] | None = None, threads: int = 0) -> list[tuple[Any, ...]]:
        """The rows of `jobs` (default: all), sorted by run id."""
    def run_track(
        self, run_id: str
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64] | None]:
        """Plans the run `run_id` again (and sails it, for a sailed run), as the sweep did:
        (planned (N, 2) [x_m, y_m], sailed (M, 2) or None), to draw it on its map. The GIL
        is released and Ctrl-C stops it (`KeyboardInterrupt`)."""
    def run_to_file(
        self,
        output: PathLike[str] | str,
        csv: PathLike[str] | str | None = None,
        overwrite: bool = False,
        threads: int = 0,
    ) -> tuple[list[tuple[Any, ...]], bool]:
        """Runs into `output`, resuming from its rows unless `overwrite`: (rows, complete)."""

def _read_sweep_table(
    path: PathLike[str] | str,
) -> tuple[list[tuple[str, str, bool]], list[tuple[Any, ...]]]: ...
def encounters(
    cases: _StrPath,
    *,
    primitives: PrimitiveSet | None = None,
    closed_loop: bool = False,
    replan_period_s: float = 5.0,
    baseline: bool = False,
    mcap_dir: _StrPath | None = None,
    overwrite: bool = False,
) -> list[dict[str, Any]]:
    """Runs the encounter suite of the case files in `cases` (scenario JSON with inline
    traffic, e.g. scenarios/encounters): one dict per case, as `usv encounters --json`
    writes them (`case`, `collisions`, `min_cpa_m`, `time_to_cpa_s`, `compliance_score`,
    `overhead`, `planning_time_s`, `braking_s` (the planner's straight braking fallback,
    None unless the search found no path), `closed_loop` or None, `metrics` per target).
    With `closed_loop` every case is also sailed with the path follower, replanning every
    `replan_period_s` seconds, and the deviating-target variants are added. `baseline`
    plans with the static planner, blind to the targets. With `mcap_dir`, each case's
    Foxglove logs with the targets are written there (`<case>.plan.mcap`, and with
    `closed_loop` `<case>.closed_loop.mcap`; existing ones only with `overwrite`). The GIL
    is released and Ctrl-C stops the suite (`KeyboardInterrupt`); bad input raises
    `InvalidInputError`."""


@final
class Traffic:
    """Other vessels: each an id, a hull (`length_m` x `beam_m`) and a constant velocity or
    a timed route (the traffic file's keys, docs/traffic-format.md)."""

    def __new__(cls, targets: Sequence[Mapping[str, Any]] | Mapping[str, Any]) -> Traffic:
        """From plain objects: a list of target dicts, or a dict with `targets`; NaN and
        infinities raise `InvalidInputError` naming the target and field."""
    @staticmethod
    def load(path: _StrPath) -> Traffic:
        """Reads a traffic file (JSON)."""
    @staticmethod
    def from_json(text: str) -> Traffic:
        """Parses a traffic file's text."""
    @staticmethod
    def from_array(
        array: npt.ArrayLike, ids: Sequence[str] | None = None
    ) -> Traffic:
        """Constant-velocity targets from an (N, 6) float array, one row a target:
        `[x_m, y_m, course_deg, speed_m_s, length_m, beam_m]` (course in compass degrees,
        the direction it moves towards); `ids` names them (default T1, T2, ...)."""
    def with_options(self, options: Mapping[str, Any]) -> Traffic:
        """The same targets treated with `options` (the traffic file's `options` keys:
        passing distance, uncertainty, ship domain, COLREGs weights; keys not given take
        their defaults); a bad key or value raises naming `options.<field>`."""
    @property
    def options(self) -> dict[str, Any]:
        """How the planner treats these targets: every `options` field, as a dict."""
    @property
    def ids(self) -> list[str]: ...
    def states_at(self, t_s: float) -> list[tuple[float, float, float, float]]:
        """Each target's (x_m, y_m, course_rad, speed_m_s) at `t_s` on the traffic clock
        (map frame, course counter-clockwise from east)."""
    def __len__(self) -> int: ...

@final
class TargetSeen:
    """One target as a plan among traffic saw it."""

    @property
    def id(self) -> str: ...
    @property
    def encounter(self) -> str:
        """Its encounter at the start: head_on, crossing_give_way, crossing_stand_on,
        overtaking, being_overtaken or no_risk."""
    @property
    def min_separation_m(self) -> float:
        """The least hull-to-hull distance along the plan's poses, as predicted (m)."""
    @property
    def min_separation_t_s(self) -> float: ...

@final
class TrafficSummary:
    """What a plan among traffic considered (`Path.traffic`)."""

    @property
    def start_time_s(self) -> float: ...
    @property
    def min_passing_distance_m(self) -> float: ...
    @property
    def min_separation_m(self) -> float | None: ...
    @property
    def waited_s(self) -> float: ...
    @property
    def braking_s(self) -> float | None:
        """How long the plan first brakes straight ahead: the fallback when the search among
        traffic found no path (None for a plan the search found)."""
    @property
    def targets(self) -> list[TargetSeen]: ...
