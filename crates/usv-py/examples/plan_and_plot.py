"""Plan the bundled Limfjord crossing with the shipped R/V Gunnerus set and plot it.

Loads maps/limfjord_crossing.yaml and its scenario (start and goal), plans with
primitives/gunnerus.usvp, and draws the map, the path, the vessel's outline every 20 s,
and the start and goal into a PNG:

    python crates/usv-py/examples/plan_and_plot.py [--out out/plan.png]
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import usv  # noqa: E402

REPO = Path(__file__).resolve().parents[3]


def footprint_at(polygon: np.ndarray, x: float, y: float, heading: float) -> np.ndarray:
    """The body-frame outline (x forward, y to port) placed at a map-frame pose."""
    c, s = math.cos(heading), math.sin(heading)
    return np.column_stack(
        [x + c * polygon[:, 0] - s * polygon[:, 1], y + s * polygon[:, 0] + c * polygon[:, 1]]
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/plan.png"), help="PNG to write")
    args = parser.parse_args()

    scenario = json.loads((REPO / "maps/limfjord_crossing.scenario.json").read_text())
    world = usv.Map.from_yaml(REPO / "maps" / scenario["map"])
    primitives = usv.PrimitiveSet.load(REPO / "primitives/gunnerus.usvp")
    # The scenario gives headings in degrees; the module takes radians.
    start, goal = ((x, y, math.radians(h)) for x, y, h in (scenario["start"], scenario["goal"]))
    path = usv.Planner(world, primitives).plan(start, goal)
    print(f"path: {path.length_m:.1f} m in {path.duration_s:.1f} s, "
          f"{path.expansions} expansions in {path.planning_time_s:.3f} s")  # fmt: skip

    fig, ax = plt.subplots(figsize=(8, 7.5))
    x0, y0, _ = world.origin
    extent = (x0, x0 + world.width * world.resolution, y0, y0 + world.height * world.resolution)
    # to_array(): row 0 is the north edge, so the image goes in with origin="upper".
    ax.imshow(world.to_array() == 0, cmap="gray", origin="upper", extent=extent, vmin=0, vmax=1)

    poses = path.poses
    polygon = np.array(primitives.spec.to_dict()["footprint"]["polygon_m"])
    next_t = 0.0
    for x, y, heading, _curvature, _speed, t in poses:
        if t >= next_t:
            ax.fill(*footprint_at(polygon, x, y, heading).T, fc="none", ec="tab:blue", lw=0.8)
            next_t = t + 20.0
    ax.plot(poses[:, 0], poses[:, 1], color="tab:red", lw=1.5, label="path")
    for (x, y, heading), colour, label in ((start, "tab:green", "start"), (goal, "tab:orange", "goal")):
        ax.plot(x, y, "o", color=colour, label=label)
        ax.arrow(x, y, 25 * math.cos(heading), 25 * math.sin(heading), color=colour, width=2)

    ax.set(xlabel="x east (m)", ylabel="y north (m)", aspect="equal",
           title=f"Limfjord crossing: {path.length_m:.1f} m in {path.duration_s:.1f} s")  # fmt: skip
    ax.legend(loc="upper left")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=120, bbox_inches="tight")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
