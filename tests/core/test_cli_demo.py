"""The ``pyltpda demo`` command itself: its short form (``--parts``) run as a user runs it, the
parts' dependencies, the exit status when a check fails, and the refusals."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import pyltpda.demos as demos
from pyltpda.cli.main import main
from pyltpda.errors import ParameterError


def test_every_part_declares_the_results_it_reads():
    """A part that reads ``ctx.objects["x"]`` runs after a part that makes "x" (REQUIRES)."""
    src = Path(demos.__file__).parent
    made = {p: set(re.findall(r'ctx\.objects\["(\w+)"\] = ', (src / f"{p}.py").read_text()))
            for p in demos.PARTS}
    for part in demos.PARTS:
        read = set(re.findall(r'ctx\.objects\["(\w+)"\](?! =)', (src / f"{part}.py").read_text()))
        before = demos.plan([part])[:-1]
        available = set().union(*(made[p] for p in before)) if before else set()
        assert read <= available, f"demo part {part!r} reads {sorted(read - available)} that no part before it makes"
        assert callable(__import__(f"pyltpda.demos.{part}", fromlist=["run"]).run)


def test_plan_keeps_the_order_given_and_adds_what_is_needed():
    assert demos.plan(None) == demos.PARTS
    assert demos.plan(["spectral"]) == ["core", "spectral"]
    assert demos.plan(["filters", "core", "spectral"]) == ["core", "filters", "spectral"]
    assert demos.plan(["ssm", "ssm"]) == ["ssm"]


def test_a_failed_check_makes_the_command_fail(tmp_path, monkeypatch, capsys):
    import pyltpda.demos.ssm as part

    ran = []
    monkeypatch.setattr(part, "run", lambda ctx: (ran.append("ssm"), ctx.check(False, "a forced failure")))
    assert main(["demo", "--output", str(tmp_path / "out"), "--parts", "ssm"]) == 1
    captured = capsys.readouterr()
    assert ran == ["ssm"] and "[FAILED] a forced failure" in captured.out
    assert "demo: 1 check(s) failed" in captured.err
    monkeypatch.setattr(part, "run", lambda ctx: ctx.check(True, "fine"))
    assert main(["demo", "--output", str(tmp_path / "out"), "--parts", "ssm"]) == 0
    assert f"demo: all checks passed; outputs in {tmp_path / 'out'}/" in capsys.readouterr().out


def test_refusals(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["demo", "--parts", "spectra"])
    assert exc.value.code == 2 and "invalid choice: 'spectra'" in capsys.readouterr().err
    with pytest.raises(ParameterError, match="demo part 'spectra' does not exist.*spectral"):
        demos.run_demo(tmp_path, ["spectra"])


@pytest.mark.slow
def test_short_demo_runs_as_a_user_runs_it(tmp_path):
    """``pyltpda demo --parts spectral`` in a fresh process: the core part it needs runs first,
    every check passes, and the files each part promises are written."""
    exe = Path(sys.executable).with_name("pyltpda")
    run = subprocess.run([str(exe), "demo", "--output", str(tmp_path / "out"), "--parts", "spectral"],
                         capture_output=True, text=True, timeout=900, check=False,
                         env={**os.environ, "MPLBACKEND": "Agg"})
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    out = run.stdout
    assert out.index("== core == (needed by spectral)") < out.index("== spectral ==")
    assert "[FAILED]" not in out and out.count("[ok]") >= 3
    assert "demo: all checks passed" in out
    files = {p.name for p in (tmp_path / "out").iterdir()}
    assert {"core.lt", "core_script.py"} <= files and any(f.startswith("spectral") for f in files), files
