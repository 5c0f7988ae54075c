"""The preprocessing part of `pyltpda demo` passes its checks on the core part's data."""

import pyltpda as lt
from pyltpda.demos import PARTS, DemoContext
from pyltpda.demos import preprocessing as part


def test_demo_part(tmp_path):
    t0 = "2016-03-01T12:00:00"
    signal = lt.TimeSeries.sine(fs=10.0, nsecs=2000.0, f=0.05, amplitude=2e-9, yunits="m", t0=t0)
    noise = lt.TimeSeries.randn(fs=10.0, nsecs=2000.0, sigma=1e-10, seed=20160301, yunits="m", t0=t0)
    data = (signal + noise) * 0.5
    data = data - data.mean()
    ctx = DemoContext(output=tmp_path, objects={"data": data})
    part.run(ctx)
    assert not ctx.failures, ctx.failures
    clean = ctx.objects["clean"]
    assert len(clean) == 18000 and clean.yunits == data.yunits
    assert (tmp_path / "preprocessing_clean.png").stat().st_size > 1000
    assert "preprocessing" in PARTS
