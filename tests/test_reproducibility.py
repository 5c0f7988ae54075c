"""The reproducibility guarantee, across processes (docs/design.md, "Reproducibility").

On one machine and build a rebuild is bit-identical whatever the thread count and the state of
numba's on-disk cache: one process compiles every kernel from a cold (empty) cache with one
thread and saves one object per compiled code path (and the raw outputs of the kernel paths no
operation takes); another, with the cache warm and two threads, rebuilds each and must get the
same bits.  Every compiled kernel of the package, found in its source, must be compiled by the
first process and loaded from the cache by the second.  Across compile targets (``NUMBA_CPU_NAME=generic``: no AVX, no
FMA) the rebuild agrees within the stated cross-machine tolerance.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pyltpda as lt

WORKER = Path(__file__).with_name("_repro_worker.py")
pytestmark = pytest.mark.xdist_group("reproducibility")


def _run(mode, folder, cache, **env):
    environ = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "OMP_NUM_THREADS": "1",
               "OPENBLAS_NUM_THREADS": "1", **env}
    out = subprocess.run([sys.executable, str(WORKER), mode, str(folder)], env=environ,
                         capture_output=True, text=True, check=False, timeout=1800)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout)


@pytest.fixture(scope="module")
def produced(tmp_path_factory):
    base = tmp_path_factory.mktemp("repro")
    cache = base / "numba-cache"           # empty: the producer compiles every kernel
    assert not cache.exists()
    report = _run("produce", base / "objects", cache, NUMBA_NUM_THREADS="1")
    return base, cache, report["kernels"]


def _kernels_in_source():
    """``module.name`` of every function compiled with numba in the package, found in its source."""
    import ast

    root = Path(lt.__file__).parent
    found = set()
    for path in root.rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef) and any(
                    "njit" in ast.unparse(d) or "numba.jit" in ast.unparse(d) for d in node.decorator_list):
                module = ".".join(("pyltpda", *path.relative_to(root).with_suffix("").parts))
                found.add(f"{module}.{node.name}")
    return found


def test_every_compiled_kernel_is_compiled_cold_by_the_producer(produced):
    """The producer's cases reach every kernel: each was compiled (a cache miss) from the empty cache.

    Kernels declared ``inline="always"`` have no code of their own: numba inlines them into their
    callers (the LPSD bin kernel), so they are reached through those.
    """
    _base, _cache, kernels = produced
    assert set(kernels) == _kernels_in_source()
    inline = {k for k, v in kernels.items() if v["inline"]}
    assert inline == {"pyltpda.spectral._lpsd._seg", "pyltpda.spectral._lpsd._seg2"}
    not_compiled = {k for k, v in kernels.items() if k not in inline and not v["misses"]}
    assert not not_compiled, f"no case of _repro_worker.py reaches {sorted(not_compiled)}"
    assert all(v["hits"] == 0 for v in kernels.values()), "the producer's cache was not empty"


def test_bit_identical_across_processes_threads_and_cache_state(produced):
    base, cache, _ = produced
    out = _run("check", base / "objects", cache, NUMBA_NUM_THREADS="2", OPENBLAS_NUM_THREADS="2")
    report, kernels = out["cases"], out["kernels"]
    assert len(report) == 24  # every case of _repro_worker.py, the raw kernel outputs included
    differing = {k: v for k, v in report.items() if not v["identical"]}
    assert not differing, f"not bit-identical after a cold → warm, 1 → 2 thread rebuild: {differing}"
    # the checker really ran warm: every kernel it called was loaded from the cache, none compiled
    # (kernels called only from other kernels are linked into their callers' cached code, and
    # inlined ones have none of their own)
    assert all(v["misses"] == 0 for v in kernels.values()), kernels
    entry = {k for k, v in kernels.items() if v["signatures"]}
    callees = {f"pyltpda.spectral._lpsd.{k}" for k in ("_i0", "_starts", "_bin", "_seg", "_seg2")}
    assert entry == set(kernels) - callees, kernels
    assert all(kernels[k]["hits"] for k in entry), kernels


def test_within_tolerance_for_another_compile_target(produced):
    base, _, _ = produced
    report = _run("check", base / "objects", base / "generic-cache", NUMBA_CPU_NAME="generic",
                  NUMBA_NUM_THREADS="2")["cases"]
    worst = max(v["max_rel"] for v in report.values())
    from pyltpda.history.rebuild import CROSS_MACHINE_RTOL

    assert worst <= CROSS_MACHINE_RTOL, report
    # the guarantee is honest: another target really rounds differently (if every case were
    # identical, the tolerance would be untested)
    assert any(not v["identical"] for v in report.values())


def test_verify_reports_which_guarantee_held():
    x = lt.TimeSeries.randn(fs=10.0, nsecs=100.0, seed=5, yunits="m").lpsd(jdes=20)
    v = lt.verify(x)
    assert v.identical and v.within_tolerance and bool(v) and str(v) == "bit-identical"
    assert v.rebuilt.equals(x) and (v.max_abs, v.max_rel) == (0.0, 0.0)


def test_allclose_and_max_difference_are_relative_to_the_largest_value():
    a = lt.TimeSeries([1e-3, 1.0, -2.0], fs=1.0, yunits="m")
    b = lt.TimeSeries([1e-3 + 1e-12, 1.0, -2.0], fs=1.0, yunits="m")
    assert not a.equals(b)
    max_abs, max_rel = a.max_difference(b)
    assert max_abs == pytest.approx(1e-12, rel=1e-3) and max_rel == pytest.approx(0.5e-12, rel=1e-3)
    assert a.allclose(b, rtol=1e-12) and not a.allclose(b, rtol=1e-13)
    assert not a.allclose(lt.TimeSeries([1e-3, 1.0, -2.0], fs=1.0, yunits="s"))  # units differ
    assert not a.allclose(lt.FrequencySeries([1e-3, 1.0, -2.0], f=[0.0, 1.0, 2.0], yunits="m"))
    nan = lt.TimeSeries([np.nan, 1.0], fs=1.0)
    assert nan.allclose(nan) and nan.max_difference(nan) == (0.0, 0.0)
    assert not nan.allclose(lt.TimeSeries([0.0, 1.0], fs=1.0))


def test_cli_rebuild_reports_the_guarantee(tmp_path, capsys):
    from pyltpda.cli.main import main

    x = lt.TimeSeries.randn(fs=10.0, nsecs=100.0, seed=5).lpsd(jdes=20)
    x.save(tmp_path / "x.lt")
    assert main(["rebuild", str(tmp_path / "x.lt")]) == 0
    assert "bit-identical" in capsys.readouterr().out


def test_only_the_stable_fast_math_flags_are_used():
    """``nsz`` with ``reassoc`` made cold and warm processes disagree (see pyltpda._numba)."""
    from pyltpda._numba import FASTMATH

    assert {"contract", "reassoc"} == FASTMATH
    root = Path(lt.__file__).parent
    for path in root.rglob("*.py"):
        text = path.read_text()
        if "njit" in text or "numba.jit" in text:
            assert "fastmath=True" not in text, path
            for flag in ("nsz", "arcp", "afn", "nnan", "ninf"):
                assert f'"{flag}"' not in text or path.name == "_numba.py", (path, flag)
