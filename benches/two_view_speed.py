#!/usr/bin/env python3
"""Two-view speed with wrong matches, against OpenCV in the same run.

For N in --points (default 300, 3000, 30000) and seeds 0..--seeds-1: a synthetic pair of 2 motions at
0.5 px with 40 % wrong matches (`multibody synth two-view --outliers 0.4`: 0.6 N scene points plus
0.4 N re-paired ones), solved with default options and n given by the release binary (the solve time
it reports in `timings_ms.total`, one core, process start and JSON excluded), and by the sequential
OpenCV USAC_MAGSAC baseline of benches/two_view_ransac_baseline.py at 2 px (timed around the calls).
Prints the median per N and the fitted growth exponent of our time in N.

    python3 benches/two_view_speed.py [--bin target/release/multibody]
"""

import argparse
import json
import math
import statistics
import os
import subprocess
import time

# One thread per solve (the CLI's default is every core): the peer is single-threaded.
os.environ["MULTIBODY_THREADS"] = "1"

import cv2
import numpy as np

from two_view_ransac_baseline import fit_opencv, segment


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", default="target/release/multibody")
    ap.add_argument("--points", default="300,3000,30000")
    ap.add_argument("--seeds", type=int, default=5)
    args = ap.parse_args()
    rows = []
    for n in [int(v) for v in args.points.split(",")]:
        ours, theirs = [], []
        for seed in range(args.seeds):
            scene = int(round(0.6 * n))
            request = subprocess.run(
                [args.bin, "synth", "two-view", "--motions", "2", "--points", str(scene), "--noise", "0.5",
                 "--outliers", "0.4", "--seed", str(seed), "--give-motions"],
                check=True, capture_output=True, text=True).stdout
            out = json.loads(subprocess.run([args.bin, "two-view", "-"], input=request, check=True,
                                            capture_output=True, text=True).stdout)
            ours.append(out["timings_ms"]["total"])
            body = json.loads(request)
            x1, x2 = np.asarray(body["x1"], dtype=np.float64), np.asarray(body["x2"], dtype=np.float64)
            cv2.setRNGSeed(seed)
            start = time.perf_counter()
            segment(x1, x2, 2, lambda a, b: fit_opencv(a, b, 2.0, cv2.USAC_MAGSAC), True)
            theirs.append(1e3 * (time.perf_counter() - start))
        rows.append((len(x1), statistics.median(ours), statistics.median(theirs)))
    print("| points | ours ms (median) | OpenCV USAC_MAGSAC sequential ms (median) | ratio |")
    print("|---|---|---|---|")
    for n, a, b in rows:
        print(f"| {n} | {a:.1f} | {b:.1f} | {a / b:.2f} |")
    if len(rows) >= 2:
        xs = [math.log(r[0]) for r in rows]
        ys = [math.log(r[1]) for r in rows]
        mx, my = statistics.mean(xs), statistics.mean(ys)
        slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
        print(f"\nfitted exponent of our time in N: {slope:.2f}")


if __name__ == "__main__":
    main()
