"""Trajectory timing on real bound plans: the old toppra spline, exact per-piece ruckig profiles stopping at
every corner, and the same with corners blended where the blend passes the collision check (the planner's).

For each problem: plan with Baseline, then time the bound plan's checked paths both ways and print, per
task, medians of the plan duration, the worst velocity / acceleration / jerk relative to the limits
(evaluated every 2 ms), and the gripper's deviation from the checked polyline (mm).
The toppra spline is rebuilt here only as the 'before' reference; the planner uses `motion/solution.py`
('blended'). A blend leaves the polyline near a corner by design, checked; its deviation is printed too.

Run: `.venv/bin/python scripts/bench_trajectory.py --seeds 5`
"""

import argparse
import itertools
import statistics

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint

from pigi_sapien.config.task import load_task
from pigi_sapien.data.session import ProblemSession
from pigi_sapien.motion.context import Context
from pigi_sapien.motion.solution import time_plan
from pigi_sapien.motion.timing import ACCELERATION, JERK, VELOCITY, TimedPath, parameterise, peak_derivatives
from pigi_sapien.paths import TASKS_DIR
from pigi_sapien.planning.scorers import BaselineScorer


def toppra_spline(path: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """The previous timing: (duration, positions every 2 ms, times)."""
    keep = [0] + [i for i in range(1, len(path)) if np.linalg.norm(path[i] - path[i - 1]) > 1e-6]
    waypoints = path[keep]
    if len(waypoints) < 2:
        return 0.0, path[:1], np.zeros(1)
    lengths = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))]
    spline = toppra.SplineInterpolator(lengths / lengths[-1], waypoints)
    dof = path.shape[1]
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.stack([-VELOCITY[:dof], VELOCITY[:dof]], axis=1)),
        toppra.constraint.JointAccelerationConstraint(np.stack([-ACCELERATION[:dof], ACCELERATION[:dof]], axis=1)),
    ]
    trajectory = toppra.algorithm.TOPPRA(constraints, spline, parametrizer="ParametrizeConstAccel").compute_trajectory(
        0.0, 0.0
    )
    times = np.arange(0.0, trajectory.duration, 0.002)
    return float(trajectory.duration), np.asarray(trajectory(times)), times


def deviation_mm(ctx: Context, samples: np.ndarray, path: np.ndarray) -> float:
    """Largest gripper distance (mm) between a sample and its nearest point on the checked polyline (the
    projection is exact, in joint space; both are then put through forward kinematics)."""
    worst = 0.0
    for q in samples[::5]:
        best, nearest = np.inf, q
        for a, b in itertools.pairwise(path):
            d = b - a
            t = float(np.clip(np.dot(q - a, d) / np.dot(d, d), 0.0, 1.0)) if np.dot(d, d) > 0 else 0.0
            dist = float(np.linalg.norm(q - (a + t * d)))
            if dist < best:
                best, nearest = dist, a + t * d
        p, r = ctx.world.end_effector_pose(q).p, ctx.world.end_effector_pose(nearest).p
        worst = max(worst, float(np.linalg.norm(np.asarray(p) - np.asarray(r))))
    return 1000 * worst


def accumulate(row: list[float], timed: TimedPath, ctx: Context, path: np.ndarray) -> None:
    """Add a timed segment to a plan's row: duration, worst limit ratios (every 2 ms), worst deviation."""
    pv, pa, pj = peak_derivatives(timed)
    row[0] += timed.duration
    ratios = (pv / VELOCITY, pa / ACCELERATION, pj / JERK)
    row[1:4] = [max(row[k + 1], *ratios[k]) for k in range(3)]
    fine = np.array([p.state(float(t))[0] for p in timed.pieces for t in np.arange(0, p.duration, 0.002)])
    if len(fine):
        row[4] = max(row[4], deviation_mm(ctx, fine, path))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--tasks", nargs="*", default=["one_fridge_table_in", "two_fridge_in"])
    args = parser.parse_args()
    print(
        f"{'task':22s} {'n':>2s} {'method':8s} {'duration s':>10s} {'v/limit':>8s} {'a/limit':>8s} "
        f"{'jerk/limit':>10s} {'gripper dev mm':>14s}"
    )
    for task in args.tasks:
        rows: dict[str, list[tuple[float, float, float, float, float]]] = {"toppra": [], "ruckig": [], "blended": []}
        for seed in range(args.seeds):
            session = ProblemSession.open(load_task(TASKS_DIR / f"{task}.yaml"), seed)
            ctx = session.ctx
            result = session.plan(BaselineScorer())
            if result.plan is None:
                continue
            totals = {m: [0.0, 0.0, 0.0, 0.0, 0.0] for m in ("toppra", "ruckig", "blended")}
            blended = time_plan(result.plan, ctx)  # corners blended where checked, in each segment's scene
            for segment in result.plan.segments:
                dur, q, _ = toppra_spline(segment.path)
                if len(q) > 3:
                    v = np.abs(np.diff(q, axis=0)).max(axis=0) / 0.002
                    a = np.abs(np.diff(q, 2, axis=0)).max(axis=0) / 0.002**2
                    j = np.abs(np.diff(q, 3, axis=0)).max(axis=0) / 0.002**3
                    old = totals["toppra"]
                    old[0] += dur
                    old[1:4] = [
                        max(old[1], *(v / VELOCITY)),
                        max(old[2], *(a / ACCELERATION)),
                        max(old[3], *(j / JERK)),
                    ]
                    old[4] = max(old[4], deviation_mm(ctx, q, segment.path))
                accumulate(totals["ruckig"], parameterise(segment.path), ctx, segment.path)
            for segment, timed_segment in zip(result.plan.segments, blended, strict=True):
                assert timed_segment.timed is not None
                accumulate(totals["blended"], timed_segment.timed, ctx, segment.path)
            for method, values in totals.items():
                rows[method].append(tuple(values))  # type: ignore[arg-type]
        for method, runs in rows.items():
            if not runs:
                continue
            med = [statistics.median(v[k] for v in runs) for k in range(5)]
            worst = [max(v[k] for v in runs) for k in range(1, 5)]
            print(
                f"{task:22s} {len(runs):2d} {method:8s} {med[0]:10.1f} {med[1]:5.2f}/{worst[0]:<4.2f} "
                f"{med[2]:5.2f}/{worst[1]:<5.2f} {med[3]:7.1f}/{worst[2]:<7.1f} {med[4]:6.1f}/{worst[3]:.1f}"
            )
    print("columns: medians over problems, then /worst; ratios above 1 break a limit")


if __name__ == "__main__":
    main()
