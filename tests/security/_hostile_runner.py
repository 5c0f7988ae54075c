"""Child process of the hostile-corpus test: load each case under a memory cap and a time limit.

Usage: python _hostile_runner.py MANIFEST.json HEADROOM_BYTES

The address space is capped (``RLIMIT_AS``) at what the process uses after
importing pyltpda plus HEADROOM_BYTES, each case runs under a time limit
(``SIGALRM``), and the peak of traced allocations (Python objects and numpy
buffers, via tracemalloc) is measured per case.  One JSON line per case on
stdout: name, outcome (refused / loaded / memory / timeout / other), error, peak.
"""

from __future__ import annotations

import json
import resource
import signal
import sys
import time
import tracemalloc


class _Timeout(BaseException):
    pass


def _alarm(_signum, _frame):
    raise _Timeout


def _vm_size() -> int:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("no VmSize")


def main() -> int:
    manifest, headroom = sys.argv[1], int(sys.argv[2])
    import h5py  # noqa: F401  (imported before the cap: its libraries map a lot of address space)
    import numpy as np  # noqa: F401

    import pyltpda as lt
    from pyltpda.errors import InvalidObjectError, ParameterError
    from pyltpda.io.hdf5 import import_hdf5

    def balanced(n: int) -> str:
        return "t" if n == 1 else f"({balanced(n // 2)}+{balanced(n - n // 2)})"

    calls = {"expression_bomb": lambda: lt.TimeSeries.from_expression(balanced(2048), fs=1e4, nsecs=1e3)}
    with open(manifest) as fh:
        cases = json.load(fh)
    cap = _vm_size() + headroom
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    signal.signal(signal.SIGALRM, _alarm)
    for case in cases:
        kind, name = case["kind"], case["name"]
        fn = {"load": lambda p: lt.load_all(p), "hdf5": import_hdf5}.get(kind)
        tracemalloc.start()
        tracemalloc.reset_peak()
        t = time.monotonic()
        signal.alarm(case.get("seconds", 60))
        outcome, error = "loaded", ""
        try:
            result = calls[name]() if kind == "call" else fn(case["path"])
            del result
        except (InvalidObjectError, ParameterError) as exc:
            outcome, error = "refused", str(exc)[:300]
        except MemoryError as exc:
            outcome, error = "memory", repr(exc)[:300]
        except _Timeout:
            outcome = "timeout"
        except Exception as exc:
            outcome, error = f"other:{type(exc).__name__}", str(exc)[:300]
        finally:
            signal.alarm(0)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        print(json.dumps({"name": name, "outcome": outcome, "error": error, "peak": peak,
                          "seconds": round(time.monotonic() - t, 3)}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
