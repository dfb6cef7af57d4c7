"""Benchmark: sample + build + settle, and crop rendering, over 10 seeds after warm-up.

Prints medians (seconds) for each of the four tasks. Run with `make bench` or
`.venv/bin/python scripts/bench_world.py [--seeds 10]`.
"""

import argparse
import statistics
import time
from pathlib import Path

from pigi_sapien.config.task import load_task
from pigi_sapien.paths import TASKS_DIR
from pigi_sapien.world.camera import add_camera, take_picture
from pigi_sapien.world.crops import object_crops
from pigi_sapien.world.realise import realise

TASKS = ("one_fridge_table_pick", "two_fridge_pick", "one_fridge_table_in", "two_fridge_in")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", type=int, default=10)
    args = parser.parse_args()
    # Warm-up: renderer start-up, shader compilation and the collision-piece cache are one-off costs.
    warm = realise(load_task(TASKS_DIR / "two_fridge_in.yaml"), 999)
    take_picture(warm.built, add_camera(warm.built, warm.spec.camera))
    print(f"{'task':24s} {'build+settle':>13s} {'crops':>8s} {'resampled':>10s}   (medians over {args.seeds} seeds)")
    for task in TASKS:
        config = load_task(Path(TASKS_DIR / f"{task}.yaml"))
        build, crop, resampled = [], [], 0
        for seed in range(args.seeds):
            t0 = time.perf_counter()
            realised = realise(config, seed)
            t1 = time.perf_counter()
            picture = take_picture(realised.built, add_camera(realised.built, realised.spec.camera))
            object_crops(realised.built, picture, realised.spec.camera.crop_size)
            t2 = time.perf_counter()
            build.append(t1 - t0)
            crop.append(t2 - t1)
            resampled += len(realised.rejections)
        print(f"{task:24s} {statistics.median(build):13.3f} {statistics.median(crop):8.3f} {resampled:10d}")


if __name__ == "__main__":
    main()
