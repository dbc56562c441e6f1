//! The engine's one error type. Every variant names what was wrong and where, and falls in
//! one [`ErrorKind`], which each face maps to one exit code (the CLI) and one exception
//! (Python): the mapping lives in one place per face.

use std::fmt;
use std::path::PathBuf;

use thiserror::Error;

use usv_dynamics::follower::FollowError;
use usv_dynamics::guidance::path::PathError;
use usv_dynamics::vessel::VesselError;
use usv_lattice::format::FormatError;
use usv_lattice::generate::GenerateError;
use usv_lattice::lattice::spec::SpecError;
use usv_lattice::map::{GeoError, MapError};
use usv_lattice::primitive::footprint::FootprintError;
use usv_lattice::search::SearchError;

/// A number or pose a user gives to an operation (the faces name it in their own words:
/// a flag at the command line, an argument in Python).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Field {
    /// The start pose.
    Start,
    /// The goal pose.
    Goal,
    /// Heuristic inflation ε.
    Epsilon,
    /// The planning time budget (seconds).
    TimeLimit,
    /// The planning expansion budget.
    MaxExpansions,
    /// The planning stored-state budget.
    MaxStates,
    /// The memory budget (MiB) of the search and of the maps and sets read for it.
    MaxMemory,
    /// The goal position tolerance (metres).
    GoalTolerance,
    /// The goal heading tolerance (radians).
    GoalHeadingTolerance,
    /// Extra obstacle inflation (metres).
    SafetyMargin,
    /// SBPL's time to turn 45° on the spot (seconds).
    SbplTurnTime,
    /// The weight of cell costs in time mode.
    CellCostWeight,
    /// How cell costs grow an edge's cost (linear or quadratic).
    CellCostShape,
    /// Nav2's Smac lattice cost rule (on or off, and what it needs of the set).
    Nav2Cost,
    /// Nav2's `non_straight_penalty`.
    Nav2NonStraightPenalty,
    /// Nav2's `change_penalty`.
    Nav2ChangePenalty,
    /// Nav2's `reverse_penalty`.
    Nav2ReversePenalty,
    /// Nav2's `rotation_penalty`.
    Nav2RotationPenalty,
    /// Nav2's `retrospective_penalty`.
    Nav2RetrospectivePenalty,
    /// The cell size of a plain image map (metres).
    MapResolution,
    /// A start heading index of a primitive set.
    Heading,
    /// The wind of a closed-loop run (speed m/s, direction).
    Wind,
    /// The current of a closed-loop run (speed m/s, direction).
    Current,
    /// The step of a closed-loop run (s).
    FollowStep,
    /// The interval between a run's recorded samples (s).
    RecordInterval,
    /// How close to the path's end counts as arrived (m).
    ArrivalRadius,
    /// How far the exact clearance is searched (m).
    ClearanceRange,
    /// A run's time limit, in planned durations.
    FollowTimeLimit,
    /// The cross-track error that triggers a replan (m).
    ReplanThreshold,
    /// The path follower of a closed-loop run, by name.
    Follower,
    /// The potential field's step (m).
    ApfStep,
    /// The gain of the potential field's repulsion (per pixel).
    RepulsionGain,
    /// The width of the potential field's repulsion (pixels).
    RepulsionWidth,
    /// Metres per pixel of the potential field's constants.
    MetresPerPixel,
    /// The largest curvature of the kinematic potential field (1/m).
    KappaMax,
    /// The potential field's step budget.
    MaxSteps,
    /// The steps without progress after which the potential field is stuck.
    StuckWindow,
    /// The progress towards the goal that counts (m).
    StuckProgress,
    /// The speed a potential-field path is sailed at (m/s).
    SailSpeed,
    /// The acceleration a potential-field path is sailed with (m/s²).
    SailAcceleration,
    /// How many start and goal pairs a comparison draws per map.
    ComparePairs,
    /// How long an open-loop simulation runs (s).
    SimDuration,
    /// Record every n-th step of an open-loop simulation.
    RecordEvery,
    /// A thruster's commanded thrust (N).
    Thrust,
    /// A thruster's commanded azimuth (rad).
    Azimuth,
    /// The initial pose η₀ (NED: m, rad).
    InitialPose,
    /// The initial velocity ν₀ (BODY: m/s, rad/s).
    InitialVelocity,
    /// A job of a sweep, by index.
    SweepJob,
    /// Worker threads.
    Threads,
    /// The closed loop's replanning period among traffic (s).
    ReplanPeriod,
    /// The traffic clock at a plan's start (s).
    TrafficStartTime,
    /// A latitude (degrees, WGS 84).
    Latitude,
    /// A longitude (degrees, WGS 84).
    Longitude,
    /// A course (degrees clockwise from true north).
    Course,
    /// A vessel's draft (m).
    Draft,
    /// The under-keel clearance kept on top of the draft (m).
    UnderKeelClearance,
    /// The depth margin at which water becomes free (m).
    DepthScale,
}

impl Field {
    /// What the field is, in words, with its unit.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Start => "start pose",
            Self::Goal => "goal pose",
            Self::Epsilon => "heuristic inflation ε",
            Self::TimeLimit => "time limit (s)",
            Self::MaxExpansions => "expansion budget",
            Self::MaxStates => "stored-state budget",
            Self::MaxMemory => "memory budget (MiB)",
            Self::GoalTolerance => "goal tolerance (m)",
            Self::GoalHeadingTolerance => "goal heading tolerance (rad)",
            Self::SafetyMargin => "safety margin (m)",
            Self::SbplTurnTime => "SBPL time to turn 45° on the spot (s)",
            Self::CellCostWeight => "cell cost weight",
            Self::CellCostShape => "cell cost shape",
            Self::Nav2Cost => "Nav2 cost rule",
            Self::Nav2NonStraightPenalty => "Nav2 non_straight_penalty (≥ 1)",
            Self::Nav2ChangePenalty => "Nav2 change_penalty (≥ 0)",
            Self::Nav2ReversePenalty => "Nav2 reverse_penalty (≥ 1)",
            Self::Nav2RotationPenalty => "Nav2 rotation_penalty (≥ 0)",
            Self::Nav2RetrospectivePenalty => "Nav2 retrospective_penalty (0 to < 1)",
            Self::MapResolution => "map resolution (m per cell)",
            Self::Heading => "start heading index",
            Self::Wind => "wind (speed m/s, direction from)",
            Self::Current => "current (speed m/s, direction towards)",
            Self::FollowStep => "simulation step (s)",
            Self::RecordInterval => "recording interval (s)",
            Self::ArrivalRadius => "arrival radius (m)",
            Self::ClearanceRange => "clearance search range (m)",
            Self::FollowTimeLimit => "run time limit (planned durations)",
            Self::ReplanThreshold => "replanning cross-track threshold (m)",
            Self::Follower => "follower",
            Self::ApfStep => "potential-field step (m)",
            Self::RepulsionGain => "repulsion gain (per pixel)",
            Self::RepulsionWidth => "repulsion width (pixels)",
            Self::MetresPerPixel => "metres per pixel (m)",
            Self::KappaMax => "largest curvature (1/m)",
            Self::MaxSteps => "step budget",
            Self::StuckWindow => "stuck window (steps)",
            Self::StuckProgress => "progress that counts (m)",
            Self::SailSpeed => "sailing speed (m/s)",
            Self::SailAcceleration => "sailing acceleration (m/s²)",
            Self::ComparePairs => "start and goal pairs per map",
            Self::SimDuration => "simulated duration (s)",
            Self::RecordEvery => "recording stride (steps)",
            Self::Thrust => "commanded thrust (N)",
            Self::Azimuth => "commanded azimuth (rad)",
            Self::InitialPose => "initial pose η₀",
            Self::InitialVelocity => "initial velocity ν₀",
            Self::SweepJob => "sweep job index",
            Self::Threads => "worker threads",
            Self::ReplanPeriod => "replanning period (s)",
            Self::TrafficStartTime => "traffic clock at the start (s)",
            Self::Latitude => "latitude (°)",
            Self::Longitude => "longitude (°)",
            Self::Course => "course (° clockwise from true north)",
            Self::Draft => "draft (m)",
            Self::UnderKeelClearance => "under-keel clearance (m)",
            Self::DepthScale => "depth scale (m)",
        }
    }
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.describe())
    }
}

/// The kinds of failure, each with one exit code and one exception in the faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// A value, setting or pose that cannot be used (exit 4, `InvalidInputError`).
    InvalidInput,
    /// An input file that cannot be read or is malformed (exit 4, `FileFormatError`).
    FileFormat,
    /// The search exhausted every reachable state (exit 2, `NoPathError`).
    NoPath,
    /// A budget (time, expansions, stored states, memory) ran out first, or a file is too
    /// large for the memory budget (exit 3, `BudgetExhaustedError`).
    BudgetExhausted,
    /// Cancelled from another thread (exit 3, `KeyboardInterrupt`).
    Cancelled,
    /// An output could not be written (exit 1, `FileFormatError`).
    Output,
}

/// Why an engine operation failed.
#[derive(Debug, Error)]
pub enum Error {
    /// A user-given number or pose is out of range.
    #[error("{field} = {value}: {reason}")]
    InvalidValue {
        /// Which input.
        field: Field,
        /// The value as given.
        value: String,
        /// What it must be.
        reason: &'static str,
    },
    /// The map's cells and the primitive set's swaths differ in size.
    #[error(
        "the map has {map_m} m cells but the primitive set `{set}` has swaths at {swath_m} m: use a map at {swath_m} m or a set made for {map_m} m"
    )]
    ResolutionMismatch {
        /// The map's cell size.
        map_m: f64,
        /// The set's swath cell size.
        swath_m: f64,
        /// The set's name.
        set: String,
    },
    /// A file whose kind its extension does not tell.
    #[error("{path}: unknown {what} file type (expected {expected})")]
    UnknownFileKind {
        /// The file.
        path: PathBuf,
        /// What kind of file was wanted (`primitive`, `map`).
        what: &'static str,
        /// The extensions understood.
        expected: &'static str,
    },
    /// A phase other than the search (reading a map or a set, preparing a planner,
    /// sailing, a suite or a sweep between its runs) was cancelled from another thread
    /// (exit 3, `KeyboardInterrupt`).
    #[error("cancelled while {during}")]
    Cancelled {
        /// The phase (`reading the map`, `reading the primitive set`, `preparing the
        /// planner`, `sailing`, `running the encounter suite`, ...).
        during: &'static str,
    },
    /// A map or primitive set whose decoded size is over the memory budget.
    #[error(
        "{path}: the {what} needs {needed_bytes} bytes decoded ({:.1} MiB), over the memory limit of {limit_mib} MiB",
        *needed_bytes as f64 / 1048576.0
    )]
    OverMemoryLimit {
        /// The file read.
        path: PathBuf,
        /// What it holds (`map`, `primitive set`).
        what: String,
        /// Its decoded size, bytes.
        needed_bytes: u64,
        /// The budget, MiB.
        limit_mib: u64,
    },
    /// A plain image map was given without its cell size.
    #[error("{path}: a plain image map needs a resolution (m per cell)")]
    MissingResolution {
        /// The image.
        path: PathBuf,
    },
    /// A format this engine reads but does not write.
    #[error("{path}: {format} files are read only here")]
    ReadOnlyFormat {
        /// The file asked for.
        path: PathBuf,
        /// The format.
        format: &'static str,
    },
    /// An output file exists and replacing it was not asked for.
    #[error("{path} exists and is not replaced unasked")]
    OutputExists {
        /// The file.
        path: PathBuf,
    },
    /// An output could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A scenario file (start and goal of a bundled map) is malformed.
    #[error("scenario {path}: {message}")]
    Scenario {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A primitive file could not be read or written.
    #[error(transparent)]
    Format(#[from] FormatError),
    /// A map could not be read or built (a cancelled reading becomes [`Error::Cancelled`]).
    #[error(transparent)]
    Map(MapError),
    /// A lattice spec could not be read or is inconsistent.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// Vessel data could not be read or is inconsistent.
    #[error(transparent)]
    Vessel(#[from] VesselError),
    /// A vessel file could not be read or is inconsistent.
    #[error("{path}: {source}")]
    VesselFile {
        /// The file.
        path: PathBuf,
        /// What is wrong in it.
        source: VesselError,
    },
    /// Primitive generation could not start.
    #[error(transparent)]
    Generate(#[from] GenerateError),
    /// A footprint polygon is unusable.
    #[error("footprint: {0}")]
    Footprint(#[from] FootprintError),
    /// The search failed (no path, budget, collision at start or goal, ...).
    #[error(transparent)]
    Search(#[from] SearchError),
    /// A plan that cannot be sailed as a path (too short, poses far apart, bad values).
    #[error("plan: {0}")]
    Path(#[from] PathError),
    /// A plan pose outside the map it is sailed on.
    #[error("plan pose {index} at ({x_m}, {y_m}) lies outside the map")]
    PlanOffMap {
        /// Which pose.
        index: usize,
        /// East (m).
        x_m: f64,
        /// North (m).
        y_m: f64,
    },
    /// A follower that cannot be built for this vessel (its thrusters) or settings.
    #[error("follower: {0}")]
    Follow(#[from] FollowError),
    /// A sweep file that cannot be read or asks for something impossible.
    #[error("sweep {path}: {message}")]
    SweepFile {
        /// The file.
        path: PathBuf,
        /// What is wrong (naming the table and key).
        message: String,
    },
    /// A sweep's output that cannot be resumed (unreadable, or another sweep's).
    #[error("sweep output {path}: {message}")]
    SweepOutput {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A traffic input (file, inline object, Python objects) that cannot be used: names
    /// the file, target and field.
    #[error(transparent)]
    Traffic(#[from] crate::traffic::TrafficError),
    /// The plan's start lies inside a target's predicted region (hull, minimum passing
    /// distance and uncertainty) at the start time.
    #[error(
        "the start lies inside the predicted region of target `{target}` (its hull, the minimum passing distance {clearance_m} m and the prediction uncertainty)"
    )]
    StartInTargetRegion {
        /// The target's id.
        target: String,
        /// The minimum passing distance in force (m).
        clearance_m: f64,
    },
    /// A position on the Earth was given for a map without a CRS.
    #[error(
        "the map has no CRS (its YAML's `crs` key): give positions in map metres, or georeference the map"
    )]
    NotGeoreferenced,
    /// A CRS that cannot hold a map, or a position it cannot take (names the CRS).
    #[error(transparent)]
    Geo(#[from] GeoError),
    /// A plan file (the JSON `usv plan` writes) that cannot be read.
    #[error("plan file {path}: {message}")]
    PlanFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// The phase named when reading a map is cancelled.
pub(crate) const READING_THE_MAP: &str = "reading the map";

impl From<MapError> for Error {
    fn from(e: MapError) -> Self {
        match e {
            MapError::Cancelled { .. } => Error::Cancelled {
                during: READING_THE_MAP,
            },
            e => Error::Map(e),
        }
    }
}

impl Error {
    /// The kind of failure, for the faces' exit codes and exceptions.
    ///
    /// ```
    /// use usv_engine::{Error, ErrorKind, Field};
    /// let e = Error::InvalidValue { field: Field::TimeLimit, value: "NaN".into(), reason: "must be finite" };
    /// assert_eq!(e.kind(), ErrorKind::InvalidInput);
    /// ```
    pub fn kind(&self) -> ErrorKind {
        match self {
            Self::InvalidValue { .. }
            | Self::ResolutionMismatch { .. }
            | Self::UnknownFileKind { .. }
            | Self::MissingResolution { .. }
            | Self::ReadOnlyFormat { .. }
            | Self::OutputExists { .. }
            | Self::Footprint(_)
            | Self::Spec(SpecError::InvalidField { .. })
            | Self::Vessel(VesselError::UnknownPreset { .. } | VesselError::UnknownVessel { .. })
            | Self::Generate(_)
            | Self::Path(_)
            | Self::PlanOffMap { .. }
            | Self::Follow(_)
            | Self::StartInTargetRegion { .. }
            | Self::NotGeoreferenced
            | Self::Geo(_) => ErrorKind::InvalidInput,
            Self::Traffic(e) => match e.problem {
                crate::traffic::TrafficProblem::InvalidValue => ErrorKind::InvalidInput,
                _ => ErrorKind::FileFormat,
            },
            Self::Format(e) if e.is_cancelled() => ErrorKind::Cancelled,
            Self::Scenario { .. }
            | Self::PlanFile { .. }
            | Self::SweepFile { .. }
            | Self::SweepOutput { .. }
            | Self::Format(_)
            | Self::Map(_)
            | Self::Spec(_)
            | Self::Vessel(_)
            | Self::VesselFile { .. } => ErrorKind::FileFormat,
            Self::Write { .. } => ErrorKind::Output,
            Self::OverMemoryLimit { .. } => ErrorKind::BudgetExhausted,
            Self::Cancelled { .. } => ErrorKind::Cancelled,
            Self::Search(e) => match e {
                SearchError::NoPath { .. } => ErrorKind::NoPath,
                SearchError::BudgetExhausted { .. } => ErrorKind::BudgetExhausted,
                SearchError::Cancelled { .. } => ErrorKind::Cancelled,
                _ => ErrorKind::InvalidInput,
            },
        }
    }

    /// Expansions done before a search failed (no path, budget, cancelled), if it ran.
    pub fn expansions(&self) -> Option<u64> {
        match self {
            Self::Search(
                SearchError::NoPath { expansions }
                | SearchError::BudgetExhausted { expansions, .. }
                | SearchError::Cancelled { expansions },
            ) => Some(*expansions),
            _ => None,
        }
    }
}

/// A result of the engine.
pub type Result<T, E = Error> = std::result::Result<T, E>;
