"""Monte-Carlo of the operational exercise on Dask: the 2-worker vs 1-worker speedup, and the pulls.

1. ``montecarlo`` of R realisations (``duration=0.5``, linearised fit) on a LocalCluster with one
   worker and with two, on this machine; RATIO = wall(1 worker) / wall(2 workers), goal ≥ 1.7
   (the realisations are independent and each runs single-threaded).
2. With ``--pulls N`` (default 50): N realisations on two workers; per parameter the mean and
   standard deviation of the pulls (goals: mean within ±0.3, standard deviation 1 ± 0.2) and the
   mean σ/CRB, written to ``bench-exercise/montecarlo.json`` with the pull histograms.

Run: ``python benchmarks/bench_exercise.py [--speedup-realisations R] [--pulls N]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from _util import report

from pyltpda.exercise.montecarlo import montecarlo


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--speedup-realisations", type=int, default=6)
    ap.add_argument("--pulls", type=int, default=50)
    ap.add_argument("--output", default=str(Path(__file__).parent / "results" / "exercise"))  # git-ignored
    args = ap.parse_args()
    r = args.speedup_realisations
    if r > 0:
        one = montecarlo(r, seed=500, workers=1, progress=False)
        two = montecarlo(r, seed=500, workers=2, progress=False)
        assert not one.failures and not two.failures, (one.failures, two.failures)
        report("exercise_montecarlo_2_vs_1_workers", one.wall_seconds / two.wall_seconds, ">= 1.7",
               f"{r} realisations: 1 worker {one.wall_seconds:.1f} s, 2 workers {two.wall_seconds:.1f} s")
    if args.pulls > 0:
        mc = montecarlo(args.pulls, seed=2000, workers=2, output=args.output, progress=None)
        s = mc.summary()
        print(f"montecarlo: {s['realisations']} realisations, {len(s['failed'])} failed, "
              f"{s['wall_seconds']:.0f} s")
        for name, p in s["parameters"].items():
            ok = abs(p["pull_mean"]) <= 0.3 and abs(p["pull_std"] - 1) <= 0.2
            print(f"PULLS {name}: mean {p['pull_mean']:+.3f} (goal ±0.3), sd {p['pull_std']:.3f} "
                  f"(goal 1 ± 0.2), sigma/CRB {p['sigma_over_crb']:.3f} {'ok' if ok else 'MISSED'}")


if __name__ == "__main__":
    main()
