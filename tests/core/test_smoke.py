import numpy as np

import pyltpda as lt


def test_sine_times_two_rebuilds_bit_for_bit():
    ts = lt.TimeSeries.sine(fs=4, nsecs=10, f=1.0, yunits="m") * 2.0
    assert np.allclose(ts.y.max(), 2.0, atol=1e-12)
    assert lt.rebuild(ts).equals(ts)
