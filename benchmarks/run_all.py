"""Run every ``benchmarks/bench_*.py`` in its own process and print its ratios.

Each benchmark measures pyltpda against its named baseline in the same run
(medians of repeats: the machine is shared and noisy) and prints lines like
``RATIO <name> = <value> (goal <= <limit>)``.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent


def main() -> int:
    only = sys.argv[1:]
    scripts = sorted(HERE.glob("bench_*.py"))
    if only:
        scripts = [s for s in scripts if any(o in s.stem for o in only)]
    status = 0
    for script in scripts:
        print(f"== {script.stem} ==", flush=True)
        proc = subprocess.run([sys.executable, str(script)], check=False)
        status |= proc.returncode
    return status


if __name__ == "__main__":
    sys.exit(main())
