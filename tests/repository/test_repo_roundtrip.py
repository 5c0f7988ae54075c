"""Property-based round trips: whatever is submitted comes back equal, with history and procinfo."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import pyltpda as lt

pytestmark = pytest.mark.xdist_group("repository")

INFO = {"experiment_title": "round trips", "experiment_description": "property-based test",
        "analysis_description": "submit then retrieve"}

_names = st.text(alphabet=st.characters(blacklist_categories=("Cs",), blacklist_characters="\0"),
                 max_size=20)
_floats = hnp.arrays(np.float64, st.integers(1, 300),
                     elements=st.floats(allow_nan=False, allow_infinity=False, width=64))
_units = st.sampled_from(["", "m", "m s^-2", "V", "rad", "m^2 Hz^-1", "N"])


@pytest.mark.filterwarnings("ignore::RuntimeWarning")
@settings(suppress_health_check=[HealthCheck.function_scoped_fixture], max_examples=25, deadline=None)
@given(y=_floats, name=_names, units=_units, fs=st.floats(1e-3, 1e4), k=st.floats(-1e3, 1e3),
       side=st.one_of(st.none(), _floats))
def test_roundtrip(repo, y, name, units, fs, k, side):
    ts = lt.TimeSeries(y, fs=fs, yunits=units, name=name, t0="2016-03-01T00:00:00.123456")
    derived = (ts * k + 1.0).set_name(name + " derived")
    if side is not None:
        derived = derived._copy(procinfo={"state": side, "note": name})
    spec = lt.FrequencySeries(np.exp(1j * y[: max(1, y.size // 2)] * 1e-300),
                              f=np.arange(max(1, y.size // 2), dtype=float) + 1.0, yunits=units, name=name)
    res = repo.submit([ts, derived, spec], **INFO)
    got = repo.retrieve_many(list(res.uuids))
    for g, o in zip(got, (ts, derived, spec), strict=True):
        assert g.equals(o), g.differences(o)
        assert g.uuid == o.uuid and g.history.node.id == o.history.node.id
    assert lt.rebuild(got[1]).equals(derived)
    if side is not None:
        assert np.array_equal(got[1].procinfo["state"], side) and got[1].procinfo["note"] == name
    found = repo.query(name=name, limit=None)  # the repository is shared by the examples
    assert {ts.uuid, spec.uuid} <= {r.uuid for r in found} and all(r.name == name for r in found)
