import numpy as np

import pyltpda as lt
from pyltpda.testing import assert_replays


def test_sine_times_two_rebuilds_bit_for_bit(tmp_path):
    ts = lt.TimeSeries.sine(fs=4, nsecs=10, f=1.0, yunits="m") * 2.0
    t = np.arange(40) / 4.0
    np.testing.assert_array_equal(ts.x, t)
    np.testing.assert_allclose(ts.y, 2.0 * np.sin(2 * np.pi * 1.0 * t), rtol=0, atol=1e-14)
    assert ts.fs == 4.0 and str(ts.yunits) == "m"
    assert [s.op for s in ts.history.steps()] == ["sine", "mul"]
    # rebuild, file, script in a fresh interpreter, repository: all bit for bit
    assert_replays(ts, tmp_path, changes={"mul": {"b": 3.0}})
