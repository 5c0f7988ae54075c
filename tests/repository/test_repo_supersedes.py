"""Results that replace earlier ones: ``submit(supersedes=...)``, ``lineage`` both ways, and
``query(superseded=...)``, on SQLite and PostgreSQL; the rebuild with new inputs that makes them."""

from __future__ import annotations

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError, RepositoryError

pytestmark = pytest.mark.xdist_group("repository")

INFO = {"experiment_title": "LPF noise run", "experiment_description": "free-fall noise, 2016 March",
        "analysis_description": "spectrum of the displacement"}


def test_a_rebuilt_result_supersedes_the_first_one(repo):
    quick = lt.TimeSeries.randn(fs=1.0, nsecs=400, seed=1, yunits="m", name="x1")
    repo.submit(quick, **INFO, keywords=["quick"])
    first = repo.retrieve(quick.uuid).psd(navs=4).set_name("psd x1")
    c1 = repo.submit(first, **INFO, keywords=["result"])
    full = lt.TimeSeries.randn(fs=1.0, nsecs=400, seed=2, yunits="m", name="x1")
    repo.submit(full, **INFO, keywords=["full"])
    # the same analysis (its history), on the full delivery
    stored_first = repo.retrieve(first.uuid)
    again = lt.rebuild(stored_first, inputs={repo.retrieve(quick.uuid): repo.retrieve(full.uuid)})
    assert again.equals(full.psd(navs=4).set_name("psd x1"))
    assert not np.array_equal(again.y, first.y)
    c2 = repo.submit(again, **INFO, keywords=["result"], supersedes={again: first.uuid})

    lin = repo.lineage(again.uuid)
    assert [r.uuid for r in lin.supersedes] == [first.uuid] and lin.superseded_by == ()
    assert [r.uuid for r in lin.ancestors] == [full.uuid]
    old = repo.lineage(c1.ids[0])
    assert [r.uuid for r in old.superseded_by] == [again.uuid] and old.supersedes == ()
    assert [r.uuid for r in old.ancestors] == [quick.uuid]
    # the link is part of the sealed submission
    assert repo.collection(c2.collection_id).reference_ids == (f"{again.uuid} supersedes {first.uuid}",)
    assert [r.uuid for r in repo.query(keywords="result")] == [first.uuid, again.uuid]
    assert [r.uuid for r in repo.query(keywords="result", superseded=False)] == [again.uuid]
    assert [r.uuid for r in repo.query(keywords="result", superseded=True)] == [first.uuid]
    assert len(repo.query(superseded=False)) == 3
    assert repo.fsck().clean


def test_supersedes_refusals(repo):
    a = lt.TimeSeries.randn(fs=1.0, nsecs=10, seed=1, name="a")
    b = lt.TimeSeries.randn(fs=1.0, nsecs=10, seed=2, name="b")
    repo.submit(a, **INFO)
    with pytest.raises(ParameterError, match="not one of the objects submitted"):
        repo.submit(b, **INFO, supersedes={a: a.uuid})
    with pytest.raises(RepositoryError, match="is not in"):
        repo.submit(b, **INFO, supersedes={b: "no-such-uuid"})
    with pytest.raises(ParameterError, match="itself"):
        repo.submit(a, **INFO, supersedes={a: a.uuid})
    with pytest.raises(ParameterError, match="must be a dict"):
        repo.submit(b, **INFO, supersedes=[a.uuid])
    with pytest.raises(ParameterError, match="superseded=1"):
        repo.query(superseded=1)
    assert repo.count() == 1
