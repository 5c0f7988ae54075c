"""Security-related costs: loading long histories is linear; `import pyltpda` skips SQLAlchemy.

* ``load_8x_steps``: time to load a chain of 8000 steps over 8 × the time for 1000 steps
  (goal ≤ 1.5: linear; the loader that re-walked ancestors for every node id gave ~10).
* ``load_vs_save``: loading the 8000-step file over saving it (goal ≤ 4: loading also recomputes
  and checks every node).
* ``import_without_repository``: CPU time of ``import pyltpda`` over that of
  ``import pyltpda; pyltpda.Repository`` (goal ≤ 0.9: the repository layer is not imported eagerly).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile

from _util import interleaved, report

import pyltpda as lt


def _chain(n: int):
    x = lt.TimeSeries([1.0, -2.0], fs=1.0)
    for _ in range(n):
        x = x.abs()
    return x


def _cpu(code: str, repeat: int = 7) -> float:
    times = []
    for _ in range(repeat):
        before = os.times()
        subprocess.run([sys.executable, "-c", code], check=True)
        after = os.times()
        times.append((after.children_user - before.children_user) +
                      (after.children_system - before.children_system))
    return statistics.median(times)


def main() -> int:
    d = tempfile.mkdtemp()
    small, large = _chain(1000), _chain(8000)
    ps, pl = os.path.join(d, "s.lt"), os.path.join(d, "l.lt")
    small.save(ps)
    large.save(pl)
    t = interleaved({"small": lambda: lt.load(ps), "large": lambda: lt.load(pl),
                     "save": lambda: large.save(pl)}, repeat=5)
    report("load_8x_steps", t["large"] / (8 * t["small"]), "<= 1.5",
           f"1000 steps {t['small']:.3f} s, 8000 steps {t['large']:.3f} s")
    report("load_vs_save", t["large"] / t["save"], "<= 4", f"save {t['save']:.3f} s")
    lazy = _cpu("import pyltpda")
    eager = _cpu("import pyltpda; pyltpda.Repository")
    report("import_without_repository", lazy / eager, "<= 0.9",
           f"import {lazy:.2f} s CPU, with the repository layer {eager:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
