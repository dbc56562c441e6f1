"""The summary picture of a sweep (matplotlib): success rate and planning time per map,
cross-track error against wind and current, and the worst runs on their maps."""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Tuple, Union

from usv._usv import Sweep


def _columns(table: Any) -> Dict[str, List[Any]]:
    if hasattr(table, "to_pydict"):
        return table.to_pydict()
    rows = list(table)
    names = list(rows[0].keys()) if rows else []
    return {n: [r[n] for r in rows] for n in names}


def _track(sweep: Sweep, run_id: str) -> Tuple[Any, Any]:
    """The run's planned path and sailed track (planned again: the table holds metrics
    only), or (None, None) when it does not plan."""
    from usv._usv import UsvError

    try:
        return sweep.run_track(run_id)
    except UsvError:
        return None, None


def plot_sweep(
    table: Any,
    path: Union[str, "os.PathLike[str]"],
    sweep: Optional[Sweep] = None,
    worst: int = 3,
) -> Dict[str, Any]:
    """Draws the summary of `table` (as :func:`usv.sweep` returns it) into `path` (PNG,
    SVG or PDF by extension): success rate and median planning time per map, cross-track
    RMS against wind and against current speed, and, given the `sweep` (for its maps), the
    `worst` runs (failures first, then the largest cross-track error) drawn on their maps:
    the path planned (blue) and, for a sailed run, the track sailed (orange), both
    re-planned with `Sweep.run_track` (a run that does not plan shows the straight line
    asked for). Returns the numbers drawn (per-map success rates, the worst runs' ids, and
    per drawn run the points of its planned and sailed lines)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    c = _columns(table)
    n = len(c.get("run_id", []))
    maps = sorted(set(c.get("map", [])))
    ok = [bool(f) and not s for f, s in zip(c["found"], c["error_stage"])]
    rate = {m: float(np.mean([o for o, mm in zip(ok, c["map"]) if mm == m])) for m in maps}
    times = {m: [t for t, mm in zip(c["planning_time_s"], c["map"]) if mm == m and t is not None] for m in maps}
    xt = c.get("cross_track_rms_m", [None] * n)

    def badness(i: int) -> float:
        if not ok[i]:
            return float("inf")
        return xt[i] if xt[i] is not None else -1.0

    order = sorted(range(n), key=lambda i: (-badness(i), c["run_id"][i]))[: max(0, worst)]
    panels_on_maps = len(order) if sweep is not None else 0
    cols = max(2, panels_on_maps)
    fig = plt.figure(figsize=(4.0 * cols, 8.0 if panels_on_maps == 0 else 11.0), layout="constrained")
    rows_of_panels = 2 if panels_on_maps == 0 else 3
    ax = fig.add_subplot(rows_of_panels, 2, 1)
    ax.bar(maps, [rate[m] for m in maps], color="tab:blue")
    ax.set_ylim(0, 1)
    ax.set_ylabel("success rate")
    ax.set_title(f"{n} runs")
    ax.tick_params(axis="x", labelrotation=30)
    ax = fig.add_subplot(rows_of_panels, 2, 2)
    ax.boxplot([times[m] or [0.0] for m in maps])
    ax.set_xticks(range(1, len(maps) + 1), maps, rotation=30)
    ax.set_ylabel("planning time (s)")
    for k, (key, label) in enumerate([("wind_m_s", "wind (m/s)"), ("current_m_s", "current (m/s)")]):
        ax = fig.add_subplot(rows_of_panels, 2, 3 + k)
        pts = [(x, y) for x, y in zip(c.get(key, []), xt) if x is not None and y is not None]
        if pts:
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=8, alpha=0.6)
        ax.set_xlabel(label)
        ax.set_ylabel("cross-track RMS (m)")
    tracks: Dict[str, Dict[str, int]] = {}
    if sweep is not None:
        grids = {m[0]: m for m in sweep.maps()}
        for k, i in enumerate(order):
            name, w, h, res, (ox, oy, _yaw), blocked = grids[c["map"][i]]
            ax = fig.add_subplot(rows_of_panels, cols, 2 * cols + k + 1)
            img = np.frombuffer(blocked, dtype=np.uint8).reshape(h, w)
            ax.imshow(img, origin="lower", cmap="Greys", extent=(ox, ox + w * res, oy, oy + h * res))
            sx, sy, gx, gy = (c[k2][i] for k2 in ("start_x_m", "start_y_m", "goal_x_m", "goal_y_m"))
            planned, sailed = _track(sweep, c["run_id"][i])
            if planned is None:
                # no path (the run failed to plan): the straight line it was asked for
                ax.plot([sx, gx], [sy, gy], "--", color="tab:red", lw=1, label="asked")
            else:
                ax.plot(planned[:, 0], planned[:, 1], "-", color="tab:blue", lw=1.2, label="planned")
                tracks[c["run_id"][i]] = {"planned": len(planned)}
            if sailed is not None:
                ax.plot(sailed[:, 0], sailed[:, 1], "-", color="tab:orange", lw=1.0, label="sailed")
                tracks[c["run_id"][i]]["sailed"] = len(sailed)
            ax.plot([sx], [sy], "o", color="tab:green")
            ax.plot([gx], [gy], "*", color="tab:red", ms=10)
            why = c["error_kind"][i] or (c.get("verdict", [""] * n)[i] or "")
            ax.set_title(f"{c['run_id'][i]}\n{why}", fontsize=7)
    fig.savefig(path)
    plt.close(fig)
    return {"success_rate": rate, "worst": [c["run_id"][i] for i in order], "tracks": tracks}
