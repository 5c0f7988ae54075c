"""Acceptance: a 20-step analysis saved, loaded in a subprocess, its script run with python."""

import subprocess
import sys

import pyltpda as lt


def twenty_step_analysis():
    sig = lt.TimeSeries.sine(fs=10, nsecs=200, f=0.1, amplitude=1e-9, yunits="m", name="signal",
                             t0="2016-02-29T23:59:30")                                   # 1
    noise = lt.TimeSeries.randn(fs=10, nsecs=200, sigma=1e-10, yunits="m", seed=11,
                                t0="2016-02-29T23:59:30")                                # 2
    expr = lt.TimeSeries.from_expression("1e-11*t/200", fs=10, nsecs=200, yunits="m",
                                         t0="2016-02-29T23:59:30")                       # 3
    x = sig + noise.set_name("n")                                                        # 4, 5 (set_name)
    x = x + expr                                                                         # 6
    x = x - x.mean()                                                                     # 7, 8
    g = lt.CData(2.0, yunits="", name="g")                                               # 9
    x = x * g                                                                            # 10
    p = x**2                                                                             # 11
    p = p.sqrt()                                                                         # 12
    x = x / lt.CData(1.0, yunits="s")                                                    # 13, 14
    x = x.to_units("m s^-1")                                                             # 15
    x = x.abs()                                                                          # 16
    x = x + 1e-12                                                                        # 17
    x = x * 1.0                                                                          # 18
    x = x.real() * lt.CData(1.5, name="k")
    x = x.set_description("twenty steps")                                                # 19
    return x.set_name("result")                                                          # 20


def test_twenty_step_analysis_round_trip(tmp_path):
    obj = twenty_step_analysis()
    assert len(obj.history) >= 20
    path = tmp_path / "a.lt"
    obj.save(path)
    code = ("import sys, pyltpda as lt\n"
            "a = lt.load(sys.argv[1])\n"
            "open(sys.argv[2], 'w').write(a.history.to_script())\n"
            "assert lt.rebuild(a).equals(a)\n")
    script = tmp_path / "rebuild.py"
    subprocess.run([sys.executable, "-c", code, str(path), str(script)], check=True)
    out = tmp_path / "b.lt"
    subprocess.run([sys.executable, str(script), str(out)], check=True, capture_output=True)
    rebuilt = lt.load(out)
    assert rebuilt.equals(obj), rebuilt.differences(obj)
    assert rebuilt.y.tobytes() == obj.y.tobytes()
