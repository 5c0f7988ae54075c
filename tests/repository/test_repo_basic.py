"""Submit, retrieve, query, lineage and copy on real SQLite and PostgreSQL databases."""

from __future__ import annotations

import platform
import socket
from datetime import UTC, datetime, timedelta

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.errors import ParameterError, RepositoryError
from pyltpda.repository import Repository

pytestmark = pytest.mark.xdist_group("repository")

INFO = {"experiment_title": "LPF noise run", "experiment_description": "free-fall noise, 2016 March",
        "analysis_description": "scaled and detrended displacement"}


def _objects():
    a = lt.TimeSeries.sine(fs=10.0, nsecs=20.0, f=0.5, amplitude=2e-9, yunits="m", name="signal",
                           t0="2016-03-01T12:00:00")
    n = lt.TimeSeries.randn(fs=10.0, nsecs=20.0, sigma=1e-10, seed=7, yunits="m", name="noise",
                            t0="2016-03-01T12:00:00")
    b = (a + n).set_name("x1")
    c = (b * lt.CData(0.5, name="gain") - b.mean()).set_name("x1 scaled")
    f = lt.FrequencySeries(np.arange(1.0, 11.0), f=np.linspace(0.1, 1.0, 10), yunits="m^2 Hz^-1",
                           name="psd")
    return a, n, b, c, f


def test_submit_retrieve_equal_with_history(repo):
    objs = _objects()
    res = repo.submit(objs, **INFO, keywords=["LPF", "noise"], quantity="displacement")
    assert len(res.ids) == len(objs) == len(set(res.ids))
    assert res.uuids == tuple(o.uuid for o in objs)
    assert all(res.new)
    for obj, oid in zip(objs, res.ids, strict=True):
        by_uuid = repo.retrieve(obj.uuid)
        by_id = repo.retrieve(oid)
        for got in (by_uuid, by_id, repo.retrieve(uuid=obj.uuid), repo.retrieve(id=oid)):
            assert got.equals(obj), got.differences(obj)
            assert got.uuid == obj.uuid
            assert got.history.node.id == obj.history.node.id
            assert len(got.history) == len(obj.history)
        assert lt.rebuild(by_uuid).equals(obj)
    coll = repo.retrieve(collection=res.collection_id)
    assert [o.uuid for o in coll] == list(res.uuids)
    assert all(g.equals(o) for g, o in zip(coll, objs, strict=True))
    many = repo.retrieve_many([objs[3].uuid, res.ids[0]])
    assert many[0].equals(objs[3]) and many[1].equals(objs[0])


def test_provenance_recorded(repo):
    before = datetime.now(UTC).replace(tzinfo=None)
    res = repo.submit(_objects()[0], **INFO, additional_authors="M. Hewitson",
                      additional_comments="first look", reference_ids=[12, "abc"])
    after = datetime.now(UTC).replace(tzinfo=None)
    info = repo.collection(res.collection_id)
    assert info.host == socket.gethostname()
    assert platform.system() in info.os
    assert info.package_version == lt.__version__
    assert before <= info.submitted <= after
    assert info.submitted.microsecond != 0 or info.submitted == before  # µs resolution kept
    assert info.experiment_title == INFO["experiment_title"]
    assert info.reference_ids == ("12", "abc")
    assert info.additional_authors == "M. Hewitson" and info.additional_comments == "first look"
    assert info.object_ids == res.ids
    rec = repo.record(res.ids[0])
    assert rec.submitter == info.submitter and rec.submitted == info.submitted
    assert info.db_user == (None if repo.backend == "sqlite" else "test")


def test_idempotent_and_immutable(repo):
    a, _n, b, c, f = _objects()
    first = repo.submit([a, b], **INFO)
    again = repo.submit([a, b], **INFO)
    assert again.ids == first.ids and again.collection_id == first.collection_id
    assert again.new == (False, False)
    assert repo.count() == 2
    mixed = repo.submit([b, c], **INFO)
    assert mixed.ids[0] == first.ids[1] and mixed.new == (False, True)
    assert repo.count() == 3
    forged = (a * 3.0)
    object.__setattr__(forged, "_uuid", a.uuid)  # a different object under an existing uuid
    with pytest.raises(RepositoryError, match=a.uuid):
        repo.submit(forged, **INFO)
    with pytest.raises(RepositoryError, match=a.uuid):  # one transaction: nothing of it is stored
        repo.submit([f, forged], **INFO)
    assert repo.query(name="psd") == []
    assert repo.retrieve(a.uuid).equals(a)
    assert repo.count() == 3
    assert repo.fsck().clean


@pytest.mark.parametrize(("field", "value"), [
    ("experiment_title", "abcd"), ("experiment_title", "    abcd   "),
    ("experiment_description", "too short"), ("analysis_description", "123456789"),
    ("experiment_title", None), ("quantity", 5)])
def test_ltpda_rules(repo, field, value):
    a = _objects()[0]
    with pytest.raises(ParameterError, match=field):
        repo.submit(a, **{**INFO, field: value})
    assert repo.count() == 0


def test_submit_rejects_non_objects_and_empty(repo):
    with pytest.raises(ParameterError):
        repo.submit([], **INFO)
    with pytest.raises(ParameterError):
        repo.submit([np.zeros(3)], **INFO)
    with pytest.raises(RepositoryError):
        repo.retrieve("00000000-0000-0000-0000-000000000000")
    with pytest.raises(RepositoryError):
        repo.retrieve(12345)
    with pytest.raises(ParameterError):
        repo.retrieve()


def test_query_fields(repo):
    a, n, b, c, f = _objects()
    r1 = repo.submit([a, n], **INFO, keywords=["LPF", "Noise"])
    r2 = repo.submit([b, c, f], experiment_title="Spectra", experiment_description="spectral estimate",
                     analysis_description="welch averaged psd", keywords="psd, LPF")
    ids = lambda recs: [r.id for r in recs]  # noqa: E731
    assert ids(repo.query()) == [*r1.ids, *r2.ids]
    assert ids(repo.query(type="FrequencySeries")) == [r2.ids[2]]
    assert ids(repo.query(type=lt.TimeSeries)) == [*r1.ids, *r2.ids[:2]]
    assert ids(repo.query(name="x1")) == [r2.ids[0]]
    assert ids(repo.query(name="x")) == []
    assert ids(repo.query(keywords="noise")) == list(r1.ids)
    assert ids(repo.query(keywords=["lpf", "PSD"])) == list(r2.ids)
    assert ids(repo.query(text="WELCH")) == list(r2.ids)
    assert ids(repo.query(text="scaled")) == [*r1.ids, r2.ids[1]]  # analysis text / object name
    assert ids(repo.query(limit=2)) == list(r1.ids)
    rec = repo.record(r2.ids[2])
    assert rec.fmin == pytest.approx(0.1) and rec.fmax == pytest.approx(1.0)
    assert rec.yunits == lt.format_unit(f.yunits)
    ts = repo.record(r1.ids[0])
    assert ts.fs == 10.0 and ts.nsecs == 20.0 and ts.t0.startswith("2016-03-01T12:00:00")
    assert ts.nsamples == 200
    sub = ts.submitter
    assert ids(repo.query(submitter=sub)) == ids(repo.query())
    assert repo.query(submitter=sub + "x") == []
    now = datetime.now(UTC)
    assert ids(repo.query(submitted_after=now - timedelta(hours=1))) == ids(repo.query())
    assert repo.query(submitted_after=now + timedelta(seconds=5)) == []
    assert repo.query(submitted_before="2000-01-01T00:00:00") == []
    with pytest.raises(ParameterError, match="limit"):
        repo.query(limit=0)
    with pytest.raises(ParameterError, match="submitted_after"):
        repo.query(submitted_after="yesterday")


def test_query_overlaps(repo):
    spans = [("2016-03-01T00:00:00", 100.0), ("2016-03-01T00:01:00", 100.0), ("2016-03-02T00:00:00", 10.0)]
    objs = [lt.TimeSeries.zeros(fs=1.0, nsecs=ns, t0=t0, name=f"z{i}") for i, (t0, ns) in enumerate(spans)]
    res = repo.submit(objs, **INFO)
    ids = lambda recs: [r.id for r in recs]  # noqa: E731
    assert ids(repo.query(overlaps=("2016-03-01T00:00:30", "2016-03-01T00:00:50"))) == [res.ids[0]]
    assert ids(repo.query(overlaps=("2016-03-01T00:01:30", "2016-03-01T00:01:50"))) == list(res.ids[:2])
    assert ids(repo.query(overlaps=(lt.TimeSeries.zeros(fs=1, nsecs=1, t0="2016-03-02T00:00:05").t0,
                                    datetime(2016, 3, 3, tzinfo=UTC)))) == [res.ids[2]]
    assert repo.query(overlaps=("2016-03-05T00:00:00", "2016-03-06T00:00:00")) == []
    with pytest.raises(ParameterError, match="overlaps"):
        repo.query(overlaps=("2016-03-06T00:00:00", "2016-03-05T00:00:00"))
    with pytest.raises(ParameterError, match="overlaps"):
        repo.query(overlaps="2016")


def test_lineage(repo):
    a, n, _b, c, f = _objects()
    repo.submit([a, n], **INFO)
    repo.submit([c], **INFO)
    repo.submit([f], **INFO)
    lin = repo.lineage(a.uuid)
    assert [r.uuid for r in lin.descendants] == [c.uuid] and lin.ancestors == ()
    lin = repo.lineage(c.uuid)
    assert {r.uuid for r in lin.ancestors} == {a.uuid, n.uuid}
    assert lin.descendants == ()
    assert lin.steps == len(c.history)
    assert repo.lineage(f.uuid).ancestors == repo.lineage(f.uuid).descendants == ()


def test_copy_between_repositories(repo, tmp_path):
    a, _n, b, c, _f = _objects()
    repo.submit([a, b], **INFO, keywords=["LPF"])
    repo.submit([c], experiment_title="second", experiment_description="second submission",
                analysis_description="only the scaled series")
    other_url = f"sqlite:///{tmp_path / 'other.db'}"
    with Repository.init(other_url) as other:
        results = repo.copy_to(other, [c.uuid, a.uuid])
        assert len(results) == 2
        for obj in (a, c):
            got = other.retrieve(obj.uuid)
            assert got.equals(obj) and got.uuid == obj.uuid
            assert lt.rebuild(got).equals(obj)
        assert other.collection(results[0].collection_id).keywords == ("lpf",)
        assert repo.copy_to(other, [c.uuid])[0].new == (False,)  # idempotent
        assert other.fsck().clean


def test_node_and_blob_dedup(repo):
    a = _objects()[0]
    objs = [(a * float(k)).set_name(f"k{k}") for k in range(5)]
    repo.submit(objs, **INFO)
    repo.submit(a, **INFO)
    rep = repo.fsck()
    assert rep.clean, str(rep)
    # one sine node, 5 mul + 5 set_name nodes; one array for a, 5 results (k=1 equals a's y)
    assert rep.counts["nodes"] == 11
    assert rep.counts["arrays"] == 5


def test_large_multichunk_array(repo, monkeypatch):
    from pyltpda.repository import blobs

    monkeypatch.setattr(blobs, "CHUNK_BYTES", 4096)
    big = lt.TimeSeries.randn(fs=100.0, nsecs=100.0, seed=1, name="big")  # 10^4 samples, 20 chunks
    cplx = lt.FrequencySeries(np.exp(1j * np.arange(1000.0)), f=np.arange(1000.0), name="c")
    repo.submit([big, cplx], **INFO)
    assert repo.retrieve(big.uuid).equals(big)
    assert repo.retrieve(cplx.uuid).equals(cplx)
    assert repo.fsck().clean


def test_other_object_types_models_filters_ssm(repo):
    m = lt.PZModel(gain=1e-3, poles=[(20.0, 0.7)], iunits="N", ounits="m", name="sensor")
    d = lt.MIIR.lowpass(order=4, fc=1.0, fs=10.0)
    s = lt.ssm_model("HARMONIC_OSC_1D")
    res = repo.submit([m, d, s], **INFO)
    for obj in (m, d, s):
        got = repo.retrieve(obj.uuid)
        assert got.equals(obj), got.differences(obj)
        assert lt.rebuild(got).equals(obj)
    rec = repo.record(res.ids[0])
    assert rec.model_type == "PZModel" and rec.yunits == "m" and rec.xunits == "N"
    assert repo.record(res.ids[1]).model_type == "MIIR" and repo.record(res.ids[1]).fs == 10.0
    assert repo.record(res.ids[2]).model_type == s.type_name
    assert [r.uuid for r in repo.query(type="PZModel")] == [m.uuid]
    assert repo.fsck().clean


def test_multi_output_operation(repo):
    ts = lt.TimeSeries.randn(fs=10.0, nsecs=100.0, seed=3, name="r", t0="2016-03-01T00:00:00")
    pieces = lt.split(ts, times=[10.0, 50.0, 60.0, 80.0])
    assert len(pieces) == 2 and pieces[0].history.node.output is not None
    repo.submit(pieces, **INFO)
    repo.submit(pieces[1], **INFO)
    for p in pieces:
        got = repo.retrieve(p.uuid)
        assert got.equals(p) and got.history.node.id == p.history.node.id
        assert lt.rebuild(got).equals(p)
    rec = repo.record(pieces[1].uuid)
    assert rec.nsecs == pytest.approx(20.0)
    assert [r.uuid for r in repo.query(overlaps=("2016-03-01T00:01:05", "2016-03-01T00:01:10"))] == [pieces[1].uuid]
    many = lt.split(ts, times=[v for i in range(50) for v in (float(i), i + 0.5)])
    res = repo.submit(many, **INFO)
    got = repo.retrieve(collection=res.collection_id)
    assert all(g.equals(p) for g, p in zip(got, many, strict=True))
    assert lt.rebuild(repo.retrieve(many[37].uuid)).equals(many[37])
    rep = repo.fsck()
    assert rep.clean, str(rep)
    # the 52 outputs of two split calls share their calls' parameters: stored once per call
    assert rep.counts["nodes"] == 1 + 2 + 50 and rep.counts["parameter sets"] == 3
