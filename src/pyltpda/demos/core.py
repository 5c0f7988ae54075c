"""Demo part: objects with units, arithmetic, history, files, rebuild, script."""

from __future__ import annotations

import subprocess
import sys

import pyltpda as lt
from pyltpda.demos import DemoContext


def run(ctx: DemoContext) -> None:
    signal = lt.TimeSeries.sine(fs=10.0, nsecs=2000.0, f=0.05, amplitude=2e-9, yunits="m",
                                name="signal", t0="2016-03-01T12:00:00")
    noise = lt.TimeSeries.randn(fs=10.0, nsecs=2000.0, sigma=1e-10, seed=20160301, yunits="m",
                                t0="2016-03-01T12:00:00", name="noise")
    data = (signal + noise).set_name("x1")
    gain = lt.CData(0.5, yunits="", name="gain")
    scaled = (data * gain - data.mean()).set_name("x1 scaled")
    ctx.objects["data"] = scaled
    ctx.say(repr(scaled))
    ctx.say(f"  rms = {scaled.rms()!r}")

    path = ctx.output / "core.lt"
    scaled.save(path)
    code = ("import pyltpda as lt, sys; a = lt.load(sys.argv[1]); b = lt.rebuild(a); "
            "print('equal' if b.equals(a) else 'DIFFERENT: ' + '; '.join(b.differences(a)))")
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True,
                         check=False)
    ctx.check(out.stdout.strip() == "equal", f"loaded in a new process and rebuilt: {out.stdout.strip()}"
              + (f" {out.stderr.strip()}" if out.returncode else ""))
    script = scaled.history.to_script()
    ctx.say("  reconstruction script (scaled.history.to_script()):")
    for line in script.strip().splitlines():
        ctx.say("    " + line)
    (ctx.output / "core_script.py").write_text(script)
    ctx.check(lt.rebuild(scaled).equals(scaled), "rebuild in this process equals the original")
    fig = lt.iplot(scaled, title="demo data")
    fig.savefig(ctx.output / "core_timeseries.png")
    ctx.say(f"  wrote {ctx.output / 'core_timeseries.png'}")
