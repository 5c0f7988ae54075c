"""Bad input to the noise generators and whiteners: clear errors naming the parameter and value."""

import numpy as np
import pytest

import pyltpda as lt
from pyltpda import validation
from pyltpda.errors import ParameterError, ParameterTypeError, SizeLimitError

F = np.linspace(0, 5, 101)
GOOD = lt.FrequencySeries(np.full(F.size, 0.2), f=F, yunits="V^2 Hz^-1")


def test_franklin_needs_more_poles_than_zeros():
    with pytest.raises(ParameterError, match="1 zeros and 1 poles"):
        lt.TimeSeries.from_pzmodel(lt.PZModel(poles=[1.0], zeros=[2.0]), fs=10, nsecs=10, seed=1)


def test_franklin_unstable_pole():
    with pytest.raises(ParameterError, match="outside the open left half plane"):
        lt.TimeSeries.from_pzmodel(lt.PZModel(poles=[-1.0]), fs=10, nsecs=10, seed=1)


@pytest.mark.parametrize("value, what", [(-1.0, "negative at f="), (np.nan, "not finite at f=")])
def test_psd_negative_or_nan(value, what):
    y = np.full(F.size, 0.2)
    y[7] = value
    with pytest.raises(ParameterError, match=what):
        lt.noisegen1d(lt.FrequencySeries(y, f=F), fs=10, nsecs=10, seed=1)


def test_csd_not_psd_names_the_frequency():
    c = np.full(F.size, 0.1 + 0j)
    c[40] = 0.5  # coherence 6.25 at 2 Hz
    with pytest.raises(ParameterError, match=r"not positive semi-definite at f=2 Hz"):
        lt.noisegen2d(GOOD, lt.FrequencySeries(c, f=F), GOOD, fs=10, nsecs=10, seed=1)


def test_model_must_cover_fs_half_and_low_end():
    short = lt.FrequencySeries(np.full(50, 0.2), f=np.linspace(0, 2, 50))
    with pytest.raises(ParameterError, match="fs/2=5 Hz"):
        lt.noisegen1d(short, fs=10, nsecs=10, seed=1)
    late = lt.FrequencySeries(np.full(50, 0.2), f=np.linspace(1, 5, 50))
    with pytest.raises(ParameterError, match="1/nsecs=0.1 Hz"):
        lt.noisegen1d(late, fs=10, nsecs=10, seed=1)
    x = lt.noisegen1d(late, fs=10, nsecs=10, seed=1, extrapolate=True)
    assert len(x) == 100


def test_too_long_refused_before_allocating():
    with pytest.raises(SizeLimitError, match=r"noisegen1d: nsecs=1e\+?15.* samples|nsecs=1000000000000000.0 .* samples"):
        lt.noisegen1d(GOOD, fs=10, nsecs=1e15, seed=1)
    with pytest.raises(SizeLimitError, match="from_pzmodel: nsecs="):
        lt.TimeSeries.from_pzmodel(lt.PZModel(poles=[1.0]), fs=10, nsecs=1e15, seed=1)
    # the limit counts every channel, and follows pyltpda.validation.limits
    with validation.limits(max_samples=150), pytest.raises(SizeLimitError, match=r"2 channels"):
        lt.noisegen2d(GOOD, None, GOOD, fs=10, nsecs=10, seed=1)


def test_other_parameters():
    with pytest.raises(ParameterError, match="fs="):
        lt.noisegen1d(GOOD, fs=-1, nsecs=10, seed=1)
    with pytest.raises(ParameterError, match="not a whole number"):
        lt.noisegen1d(GOOD, fs=10, nsecs=0.05, seed=1)
    with pytest.raises(ParameterTypeError, match="str"):
        lt.noisegen1d("psd", fs=10, nsecs=10, seed=1)
    with pytest.raises(ParameterError, match="max_order"):
        lt.noisegen1d_filter(GOOD, fs=10, max_order=0)
    with pytest.raises(ParameterError, match="state"):
        lt.TimeSeries.from_pzmodel(lt.PZModel(poles=[1.0]), fs=10, nsecs=10, seed=1, state={"y": [1, 2]})
    x = lt.TimeSeries.randn(fs=10, nsecs=10, seed=1)
    zero = lt.FrequencySeries(np.where(F > 1, 0.2, 0.0), f=F)
    with pytest.raises(ParameterError, match="zero at f=0 Hz"):
        x.whiten1d(zero)
    with pytest.raises(ParameterError, match="estimator="):
        x.whiten1d(estimator="magic")
    with pytest.raises(ParameterError, match="ntaps="):
        x.firwhiten(ntaps=10)
