"""Shared fixtures of the `usv` Python test suite.

The CLI binary comes from the environment variable USV_CLI (the test script sets it to
target/debug/usv); tests that compare against the CLI fail, not skip, without it.

The expensive CLI runs (a debug build takes ~26 s for `usv analyse`, ~3 s per crossing
plan) and mypy's stubtest are started in the background as soon as collection finishes,
at the lowest CPU priority, one at a time, and only if a collected test asks for them. They
run on the core that the (mostly single-threaded) tests leave idle, and `nice 19` keeps
them out of the way of the two timing tests.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]
PY_ROOT = REPO / "crates" / "usv-py"
MAPS = REPO / "maps"
PRIMITIVES = REPO / "primitives"

CROSSING_YAML = MAPS / "limfjord_crossing.yaml"
CROSSING_SCENARIO = MAPS / "limfjord_crossing.scenario.json"
THESIS_SCENE_YAML = MAPS / "thesis_scene.yaml"
THESIS_SCENE_SCENARIO = MAPS / "thesis_scene.scenario.json"
GUNNERUS_USVP = PRIMITIVES / "gunnerus.usvp"
THESIS_USVP = PRIMITIVES / "thesis.usvp"
THESIS_TOML = PRIMITIVES / "thesis.toml"
VESSEL_TOML = REPO / "crates" / "usv-dynamics" / "vessels" / "gunnerus.toml"
NAV2_JSON = REPO / "crates" / "usv-lattice" / "tests" / "data" / "nav2_small_lattice.json"
# the thesis' own SBPL set, a byte-identical copy of the reference the project was given
THESIS_MPRIM_FIXTURE = REPO / "crates" / "usv-lattice" / "tests" / "data" / "thesis_test1.mprim"

# A tiny lattice: 8 headings, one speed, turns of at most 45°; 24 primitives from 6 solves.
TINY_SPEC_TOML = """\
name = "tiny"
resolution_m = 1.0
headings = "uniform8"
heading_changes = [-1, 0, 1]

[[speeds]]
speed_m_s = 1.5
curvatures_1_m = [0.0]
max_curvature_1_m = 0.2

[generation]
knots = 6
continuous_curvature = false
length_factor = 2.0
max_ring = 8

[footprint]
polygon_m = [[1.0, 0.0], [0.6, 0.5], [-1.0, 0.5], [-1.0, -0.5], [0.6, -0.5]]
margin_m = 0.0
"""


def interrupted(call) -> bool:
    """Runs `call` with a Ctrl-C (`interrupt_main`) 20 ms in; whether it raised
    KeyboardInterrupt before returning (`finished` tells an interrupt inside the call from
    one after it returned)."""
    import _thread

    finished = False
    timer = threading.Timer(0.02, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
            finished = True
            time.sleep(5.0)  # a late interrupt lands here, not in another test
    finally:
        timer.cancel()
    return not finished


def deg(d: float) -> float:
    return math.radians(d)


def load_scenario(path: Path) -> dict[str, Any]:
    return json.loads(path.read_text())


def pose_rad(p: list[float]) -> tuple[float, ...]:
    """A scenario pose [x, y, heading_deg(, speed)] with the heading in radians."""
    return (p[0], p[1], deg(p[2]), *p[3:])


def cli_pose(p: list[float]) -> str:
    """A scenario pose [x, y, heading_deg(, speed)] as the CLI's X,Y,HEADING_DEG[,SPEED]."""
    return ",".join(repr(float(v)) for v in p)


def _cli_path() -> Path | None:
    value = os.environ.get("USV_CLI")
    if not value:
        return None
    path = Path(value)
    if not path.is_absolute() and not path.exists():
        path = REPO / path
    return path if path.is_file() and os.access(path, os.X_OK) else None


def require_cli() -> Path:
    path = _cli_path()
    if path is None:
        pytest.fail(
            f"USV_CLI={os.environ.get('USV_CLI')!r}: set USV_CLI to the `usv` binary "
            "(e.g. target/debug/usv); the tests compare the module with it",
            pytrace=False,
        )
    return path


# ------------------------------------------------------------------ background jobs


@dataclass
class Job:
    name: str
    argv: list[str]
    outputs: dict[str, Path] = field(default_factory=dict)
    done: threading.Event = field(default_factory=threading.Event)
    result: subprocess.CompletedProcess[str] | None = None
    error: BaseException | None = None

    def wait(self, timeout: float = 600.0) -> subprocess.CompletedProcess[str]:
        if not self.done.wait(timeout):
            pytest.fail(f"background job {self.name} did not finish in {timeout} s")
        if self.error is not None:
            raise self.error
        assert self.result is not None
        return self.result


class Background:
    """Runs jobs one after another in a daemon thread, at nice 19."""

    def __init__(self) -> None:
        self.dir = Path(tempfile.mkdtemp(prefix="usv-py-tests-"))
        self.jobs: dict[str, Job] = {}
        self._order: list[str] = []
        self._current: subprocess.Popen[str] | None = None
        self._stop = False
        self._thread: threading.Thread | None = None

    def add(self, job: Job) -> None:
        self.jobs[job.name] = job
        self._order.append(job.name)

    def start(self) -> None:
        self._thread = threading.Thread(target=self._run, name="usv-background", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        for name in self._order:
            job = self.jobs[name]
            if self._stop:
                job.error = RuntimeError("session ended")
                job.done.set()
                continue
            try:
                self._current = subprocess.Popen(
                    job.argv,
                    stdout=subprocess.PIPE,
                    stderr=subprocess.PIPE,
                    text=True,
                    cwd=REPO,
                    preexec_fn=lambda: os.nice(19),
                )
                out, err = self._current.communicate()
                job.result = subprocess.CompletedProcess(
                    job.argv, self._current.returncode, out, err
                )
            except BaseException as e:  # noqa: BLE001 - handed to the waiting test
                job.error = e
            finally:
                self._current = None
                job.done.set()

    def stop(self) -> None:
        self._stop = True
        proc = self._current
        if proc is not None and proc.poll() is None:
            proc.kill()
        shutil.rmtree(self.dir, ignore_errors=True)


_BACKGROUND = Background()


def _crossing_poses(direction: str) -> tuple[list[float], list[float]]:
    sc = load_scenario(CROSSING_SCENARIO)
    start, goal = list(sc["start"]), list(sc["goal"])
    if direction == "forward":
        return start, goal
    # The way back: from the goal to the start, bow north-to-south.
    return [goal[0], goal[1], goal[2] + 180.0], [start[0], start[1], start[2] + 180.0]


def _jobs(cli: Path | None) -> list[Job]:
    jobs: list[Job] = []
    d = _BACKGROUND.dir
    stubtest = [
        sys.executable,
        "-m",
        "mypy.stubtest",
        "usv",
        "--mypy-config-file",
        str(d / "mypy.ini"),
    ]
    allowlist = Path(__file__).with_name("stubtest_allowlist.txt")
    if allowlist.exists():
        stubtest += ["--allowlist", str(allowlist)]
    if cli is None:
        return [Job("stubtest", stubtest)]
    for direction in ("forward", "reverse"):
        start, goal = _crossing_poses(direction)
        out = {k: d / f"crossing_{direction}.{k}" for k in ("json", "mcap", "svg")}
        jobs.append(
            Job(
                f"cli_crossing_{direction}",
                [
                    str(cli), "plan",
                    "--map", str(CROSSING_YAML),
                    "--primitives", str(GUNNERUS_USVP),
                    "--start", cli_pose(start),
                    "--goal", cli_pose(goal),
                    "--json", str(out["json"]),
                    "--mcap", str(out["mcap"]),
                    "--svg", str(out["svg"]),
                ],
                out,
            )
        )  # fmt: skip
    out = {"json": d / "analyse_gunnerus.json"}
    jobs.append(
        Job(
            "cli_analyse_gunnerus",
            [str(cli), "analyse", "--vessel", "gunnerus", "--json", str(out["json"])],
            out,
        )
    )
    jobs.append(Job("stubtest", stubtest))
    return jobs


BACKGROUND_FIXTURES = {
    "cli_crossing": ["cli_crossing_forward", "cli_crossing_reverse"],
    "cli_analyse": ["cli_analyse_gunnerus"],
    "stubtest_result": ["stubtest"],
}


def pytest_collection_modifyitems(session: pytest.Session, config, items) -> None:
    # Tests that wait for a background job run last, in the order the jobs finish, so the
    # rest of the suite runs while the jobs do.
    order = list(BACKGROUND_FIXTURES)

    def rank(item) -> int:
        used = [order.index(f) for f in getattr(item, "fixturenames", ()) if f in order]
        return 1 + max(used) if used else 0

    items[:] = sorted(items, key=rank)


def pytest_collection_finish(session: pytest.Session) -> None:
    wanted: set[str] = set()
    for item in session.items:
        wanted.update(getattr(item, "fixturenames", ()))
    cli = _cli_path()
    (_BACKGROUND.dir / "mypy.ini").write_text(
        f"[mypy]\ncache_dir = {_BACKGROUND.dir / 'mypy_cache'}\n"
    )
    needed = {j for f, jobs in BACKGROUND_FIXTURES.items() if f in wanted for j in jobs}
    for job in _jobs(cli):
        if job.name in needed:
            _BACKGROUND.add(job)
    if _BACKGROUND.jobs:
        _BACKGROUND.start()


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    _BACKGROUND.stop()


def background_job(name: str) -> Job:
    if name not in _BACKGROUND.jobs:
        pytest.fail(f"background job {name} was not started")
    return _BACKGROUND.jobs[name]


# ------------------------------------------------------------------ fixtures


@pytest.fixture(scope="session")
def usv_cli() -> Path:
    return require_cli()


@pytest.fixture(scope="session")
def stubtest_result() -> subprocess.CompletedProcess[str]:
    return background_job("stubtest").wait()


@pytest.fixture(scope="session")
def cli_crossing(usv_cli: Path) -> dict[str, dict[str, Any]]:
    """The CLI's plans of the crossing both ways: {direction: {"json", "mcap", "svg",
    "start", "goal"}} (poses as in the scenario, headings in degrees)."""
    out: dict[str, dict[str, Any]] = {}
    for direction in ("forward", "reverse"):
        job = background_job(f"cli_crossing_{direction}")
        r = job.wait()
        assert r.returncode == 0, f"{job.argv}\n{r.stdout}\n{r.stderr}"
        start, goal = _crossing_poses(direction)
        out[direction] = {
            "json": json.loads(job.outputs["json"].read_text()),
            "mcap": job.outputs["mcap"].read_bytes(),
            "svg": job.outputs["svg"].read_text(),
            "start": start,
            "goal": goal,
        }
    return out


@pytest.fixture(scope="session")
def cli_analyse(usv_cli: Path) -> dict[str, dict[str, Any]]:
    """`usv analyse --vessel gunnerus --json` (a debug build takes ~26 s of CPU)."""
    job = background_job("cli_analyse_gunnerus")
    r = job.wait()
    assert r.returncode == 0, f"{job.argv}\n{r.stdout}\n{r.stderr}"
    return {"gunnerus": json.loads(job.outputs["json"].read_text())}


def run_cli(cli: Path, *args: str | os.PathLike[str], timeout: float = 120.0):
    return subprocess.run(
        [str(cli), *map(str, args)], capture_output=True, text=True, timeout=timeout, cwd=REPO
    )


@pytest.fixture(scope="session")
def usv_module():
    import usv

    return usv


@pytest.fixture(scope="session")
def crossing_map(usv_module):
    return usv_module.Map.from_yaml(CROSSING_YAML)


@pytest.fixture(scope="session")
def crossing_scenario() -> dict[str, Any]:
    return load_scenario(CROSSING_SCENARIO)


@pytest.fixture(scope="session")
def thesis_scene_map(usv_module):
    return usv_module.Map.from_yaml(THESIS_SCENE_YAML)


@pytest.fixture(scope="session")
def thesis_scene_scenario() -> dict[str, Any]:
    return load_scenario(THESIS_SCENE_SCENARIO)


@pytest.fixture(scope="session")
def gunnerus_set(usv_module):
    return usv_module.PrimitiveSet.load(GUNNERUS_USVP)


@pytest.fixture(scope="session")
def thesis_set(usv_module):
    return usv_module.PrimitiveSet.load(THESIS_USVP)


@pytest.fixture(scope="session")
def thesis_spec(usv_module):
    return usv_module.LatticeSpec.from_toml(THESIS_TOML)


@pytest.fixture(scope="session")
def tiny_spec(usv_module):
    return usv_module.LatticeSpec.from_toml_str(TINY_SPEC_TOML)


@pytest.fixture(scope="session")
def crossing_planner(usv_module, crossing_map, gunnerus_set):
    return usv_module.Planner(crossing_map, gunnerus_set)


@pytest.fixture(scope="session")
def crossing_path(crossing_planner, crossing_scenario):
    """The Python plan of the crossing (forward), defaults throughout."""
    return crossing_planner.plan(
        pose_rad(crossing_scenario["start"]), pose_rad(crossing_scenario["goal"])
    )


def gil_gap(fn) -> tuple[float, float]:
    """Runs `fn` in a worker thread while this thread spins in Python.

    Returns (wall time of `fn`, the longest stretch this thread could not run). A call that
    keeps the GIL blocks this thread for its whole duration; one that releases it lets this
    thread run all along (gaps of a few switch intervals, 5 ms each)."""
    done = threading.Event()
    errors: list[BaseException] = []

    def run() -> None:
        try:
            fn()
        except BaseException as e:  # noqa: BLE001 - re-raised below
            errors.append(e)
        finally:
            done.set()

    worker = threading.Thread(target=run)
    t0 = last = time.perf_counter()
    gap = 0.0
    worker.start()
    while not done.is_set():
        now = time.perf_counter()
        gap = max(gap, now - last)
        last = now
    total = time.perf_counter() - t0
    worker.join()
    if errors:
        raise errors[0]
    return total, gap


def enclosed_goal_map(usv_module, size: int = 60, centre: tuple[int, int] = (45, 45)):
    """A free size × size map (1 m cells) with a closed square wall (2 cells thick,
    inner half-width 6 m) around `centre` (x, y in metres)."""
    cells = np.zeros((size, size), dtype=bool)
    cx, cy = centre
    for x in range(size):
        for y in range(size):
            d = max(abs(x + 0.5 - cx), abs(y + 0.5 - cy))
            if 6.0 <= d < 8.0:
                cells[size - 1 - y, x] = True  # row 0 is the north edge
    return usv_module.Map.from_array(cells, 1.0)
