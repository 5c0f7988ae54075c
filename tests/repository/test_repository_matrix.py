"""Matrices over the repository: every object type on both backends, every query field with exact
expected results, LTPDA's submission rules field by field, bad query arguments, lineage, copy."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta

import numpy as np
import pytest
from astropy.time import Time
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pyltpda as lt
from pyltpda.errors import ParameterError, RepositoryError
from pyltpda.repository import Repository

pytestmark = pytest.mark.xdist_group("repository")

INFO = {"experiment_title": "matrix tests", "experiment_description": "repository matrix",
        "analysis_description": "submitted by the matrix tests"}


def _new_url(backend, request, tmp_path_factory):
    if backend == "sqlite":
        url = f"sqlite:///{tmp_path_factory.mktemp('repo') / 'repo.db'}"
    else:
        url = request.getfixturevalue("pg_server").new_database()
    Repository.init(url).close()
    return url


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def scratch(request, tmp_path_factory):
    """One repository per backend for the tests that only add distinct new objects."""
    r = Repository(_new_url(request.param, request, tmp_path_factory))
    yield r
    assert r.fsck().clean
    r.close()


# -- every object type round-trips --------------------------------------------------------------------

def _loop():
    ctrl = lt.SSM(D=[[-2.0]], inputs=[lt.Block("HARMONIC_OSC_1D", [("position", "m")])],
                  outputs=[lt.Block("COMMAND", [("Force", "N")])])
    return lt.assemble(lt.ssm_model("HARMONIC_OSC_1D", K=2.0), ctrl).discretize(0.1)


MAKERS = {
    "ts-sine": lambda: lt.TimeSeries.sine(fs=8.0, nsecs=4.0, f=0.5, amplitude=3.0, yunits="m", name="s",
                                          t0="2016-03-01T00:00:00.25"),
    "ts-randn-derived": lambda: (lt.TimeSeries.randn(fs=4.0, nsecs=8.0, seed=3, yunits="V") * 2.0 + 1.0)
    .set_name("derived"),
    "ts-complex": lambda: lt.TimeSeries(np.exp(1j * np.arange(16.0)), fs=2.0, name="cplx"),
    "ts-procinfo": lambda: lt.TimeSeries.zeros(fs=1.0, nsecs=5.0, name="pi")._copy(
        procinfo={"state": np.arange(3.0), "note": "ü"}),
    "fs-real": lambda: lt.FrequencySeries(np.arange(1.0, 6.0), f=np.linspace(0.1, 0.5, 5), yunits="m^2 Hz^-1",
                                          name="psd"),
    "fs-complex": lambda: lt.FrequencySeries(np.exp(1j * np.arange(5.0)), f=np.arange(5.0), name="resp"),
    "xy": lambda: lt.XYData([1.0, 2.0, 3.0], x=[0.0, 1.0, 4.0], xunits="s", yunits="V", name="xy"),
    "cdata-2d": lambda: lt.CData(np.arange(6.0).reshape(2, 3), yunits="m", name="c2"),
    "cdata-scalar": lambda: lt.CData(0.5, name="gain"),
    "pzmodel": lambda: lt.PZModel(gain=1e-3, poles=[(20.0, 0.7), 3.0], zeros=[1.0], iunits="N", ounits="m",
                                  name="pz"),
    "rational": lambda: lt.Rational([1.0, 2.0], [1.0, 3.0, 5.0], iunits="N", ounits="m", name="rat"),
    "parfrac": lambda: lt.ParFrac([1.0], [-2.0], [0.5], name="pf"),
    "miir": lambda: lt.MIIR.lowpass(order=3, fc=1.0, fs=10.0),
    "mfir": lambda: lt.MFIR.lowpass(ntaps=9, fc=1.0, fs=10.0),
    "filterbank": lambda: lt.FilterBank([lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0),
                                         lt.MIIR.highpass(order=2, fc=2.0, fs=10.0)], name="bank"),
    "ssm-builtin": lambda: lt.ssm_model("SMD", SMD_W=0.4),
    "ssm-discrete": lambda: lt.ssm_model("SIMPLE_PENDULUM").discretize(0.05, method="tustin"),
    "ssm-loop": _loop,
    "timespan": lambda: lt.Timespan("2016-03-01T00:00:00", duration=10.0, name="span"),
}


@pytest.mark.parametrize("kind", list(MAKERS))
def test_every_object_type_roundtrips(scratch, kind):
    obj = MAKERS[kind]()
    before = scratch.count()
    res = scratch.submit(obj, **INFO, keywords=[kind])
    assert res.new == (True,) and scratch.count() == before + 1
    for got in (scratch.retrieve(obj.uuid), scratch.retrieve(res.ids[0]), scratch.retrieve_many([obj.uuid])[0]):
        assert type(got) is type(obj)
        assert got.equals(obj), got.differences(obj)
        assert got.uuid == obj.uuid and got.history.node.id == obj.history.node.id
    got = scratch.retrieve(obj.uuid)
    assert lt.rebuild(got).equals(obj)
    ns = {}  # the retrieved history writes a script that makes the object again
    exec(compile(got.history.to_script(), "<script>", "exec"), ns)
    assert ns["result"].equals(obj)
    if isinstance(obj, lt.SSM) and obj.settable_parameters:  # the builder recipe survives the database
        p = obj.settable_parameters[0]
        v = obj.parameters[p].value * 1.5 + 0.1
        np.testing.assert_array_equal(got.set_parameters(**{p: v}).A, obj.set_parameters(**{p: v}).A)
    rec = scratch.record(obj.uuid)
    assert rec.type == obj.type_name and rec.name == obj.name and rec.id == res.ids[0]
    assert [r.uuid for r in scratch.query(keywords=kind)] == [obj.uuid]
    again = scratch.submit(obj, **INFO, keywords=[kind])
    assert again.new == (False,) and again.ids == res.ids and scratch.count() == before + 1


@pytest.mark.parametrize(("kind", "fields"), [
    ("ts-sine", {"fs": 8.0, "nsecs": 4.0, "nsamples": 32, "yunits": "m", "t0": "2016-03-01T00:00:00.250",
                 "fmin": None, "model_type": None}),
    ("fs-real", {"fmin": 0.1, "fmax": 0.5, "nsamples": 5, "yunits": "m^2 Hz^-1", "t0": None, "fs": None}),
    ("xy", {"nsamples": 3, "yunits": "V", "xunits": "s", "t0": None}),
    ("cdata-2d", {"nsamples": 6, "yunits": "m", "t0": None, "model_type": None}),
    ("pzmodel", {"model_type": "PZModel", "yunits": "m", "xunits": "N"}),
    ("rational", {"yunits": "m", "xunits": "N"}),
    ("miir", {"model_type": "MIIR", "fs": 10.0}),
    ("mfir", {"fs": 10.0})])
def test_record_metadata_per_type(scratch, kind, fields):
    obj = MAKERS[kind]().set_name(f"meta {kind}")
    scratch.submit(obj, **INFO)
    rec = scratch.record(obj.uuid)
    for key, want in fields.items():
        got = getattr(rec, key)
        if isinstance(want, float):
            assert got == pytest.approx(want, rel=1e-12), key
        elif key == "t0" and want is not None:
            assert got.startswith(want[:19]) and Time(got).unix == pytest.approx(Time(want).unix, abs=1e-6)
        else:
            assert got == want, (key, got)


# -- LTPDA submission rules, field by field -----------------------------------------------------------

_fresh_counter = iter(range(10**6))


def _fresh():
    return lt.TimeSeries.zeros(fs=1.0, nsecs=2.0, name=f"fresh {next(_fresh_counter)}")


REFUSED = [
    ("experiment_title", "abcd"), ("experiment_title", "  abcd   "), ("experiment_title", ""),
    ("experiment_title", None), ("experiment_title", 12345), ("experiment_title", b"abcdef"),
    ("experiment_title", "abc\0def"),
    ("experiment_description", "123456789"), ("experiment_description", " " * 20),
    ("experiment_description", "\t123456789\n"), ("experiment_description", None),
    ("experiment_description", ["a long description"]), ("experiment_description", "0123456789\0"),
    ("analysis_description", "short"), ("analysis_description", "         x"),
    ("analysis_description", None), ("analysis_description", 1.5), ("analysis_description", "a\0bcdefghijk"),
    ("quantity", 5), ("quantity", ["m"]), ("quantity", "dis\0placement"),
    ("additional_authors", 7), ("additional_authors", "M.\0H."),
    ("additional_comments", {"a": 1}), ("additional_comments", "\0"),
    ("keywords", [True]), ("keywords", [1.5]), ("keywords", [None]), ("keywords", ["ok", "bad\0"]),
    ("keywords", [b"bytes"]), ("keywords", ["k" * 201]),  # longer keywords were cut, then not found
    ("reference_ids", [False]), ("reference_ids", [2.0]), ("reference_ids", [None]),
    ("reference_ids", "12,3\0"),
]


@pytest.mark.parametrize(("field", "value"), REFUSED, ids=[f"{f}={v!r}" for f, v in REFUSED])
def test_submission_rule_refuses(scratch, field, value):
    before = scratch.count()
    obj = _fresh()
    with pytest.raises(ParameterError, match=field):
        scratch.submit(obj, **{**INFO, field: value})
    assert scratch.count() == before
    with pytest.raises(RepositoryError):
        scratch.retrieve(obj.uuid)


ACCEPTED = [
    ("experiment_title", "abcde", "abcde"), ("experiment_title", "  abcde ", "  abcde "),
    ("experiment_title", "名前名前名", "名前名前名"),
    ("experiment_description", "0123456789", "0123456789"),
    ("analysis_description", " 0123456789 ", " 0123456789 "),
    ("quantity", None, None), ("quantity", "", ""), ("quantity", "displacement", "displacement"),
    ("additional_authors", None, None), ("additional_authors", "M. Hewitson", "M. Hewitson"),
    ("additional_comments", "it's 100% fine", "it's 100% fine"),
    ("keywords", "LPF, Noise ,lpf", ("lpf", "noise")), ("keywords", ["B", "a", "b"], ("a", "b")),
    ("keywords", [], ()), ("keywords", "", ()), ("keywords", ["Straße"], ("strasse",)),
    ("keywords", [" x ", ""], ("x",)), ("keywords", [12], ("12",)),
    ("keywords", ["k" * 200], ("k" * 200,)),
    ("reference_ids", [12, "abc"], ("12", "abc")), ("reference_ids", "1, 2,3", ("1", "2", "3")),
    ("reference_ids", (), ()),
]


@pytest.mark.parametrize(("field", "value", "stored"), ACCEPTED, ids=[f"{f}={v!r}"[:40] for f, v, _ in ACCEPTED])
def test_submission_rule_accepts_and_stores(scratch, field, value, stored):
    obj = _fresh()
    res = scratch.submit(obj, **{**INFO, field: value})
    info = scratch.collection(res.collection_id)
    assert getattr(info, field) == stored
    assert info.object_ids == res.ids
    assert scratch.retrieve(obj.uuid).equals(obj)


@pytest.mark.parametrize("bad", [[], (), [np.zeros(3)], [1.0], ["a uuid"], [lt.Window("Hanning", 8)]])
def test_submit_refuses_non_objects(scratch, bad):
    before = scratch.count()
    with pytest.raises(ParameterError, match="objs"):
        scratch.submit(bad, **INFO)
    assert scratch.count() == before


@pytest.mark.parametrize("key", [True, 1.5, None, b"x", [1]])
def test_retrieve_bad_keys(scratch, key):
    with pytest.raises(ParameterError):
        scratch.retrieve(key)


@pytest.mark.parametrize("key", [10**9, -1, 0, "00000000-0000-0000-0000-000000000000", "not a uuid", "' OR 1=1 --"])
def test_retrieve_missing_names_key(scratch, key):
    with pytest.raises(RepositoryError, match=str(key) if isinstance(key, int) else "not in"):
        scratch.retrieve(key)
    with pytest.raises(RepositoryError):
        scratch.retrieve_many([key])


@pytest.mark.parametrize("coll", [True, "1", 1.0])
def test_retrieve_collection_must_be_int(scratch, coll):
    with pytest.raises(ParameterError, match="collection"):
        scratch.retrieve(collection=coll)


# -- queries: a fixed stock, every field, exact expected results --------------------------------------

T0 = "2016-03-01T00:00:00"
T0U = Time(T0, scale="utc").unix
D2 = "2016-03-02T00:00:00"


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def stock(request, tmp_path_factory):
    """Three submissions of known objects; returns (repo, {name: id}, [collection records])."""
    r = Repository(_new_url(request.param, request, tmp_path_factory))
    alpha = lt.TimeSeries.zeros(fs=1.0, nsecs=100.0, t0=T0, name="alpha", yunits="m")
    beta = lt.TimeSeries.zeros(fs=1.0, nsecs=100.0, t0="2016-03-01T00:01:00", name="beta", yunits="m")
    gamma = lt.FrequencySeries(np.ones(4), f=[0.1, 0.2, 0.5, 1.0], name="gamma", yunits="m^2 Hz^-1")
    delta = lt.PZModel(gain=2.0, poles=[1.0], iunits="N", ounits="m", name="delta")
    alpha3 = lt.TimeSeries.zeros(fs=2.0, nsecs=10.0, t0=D2, name="alpha").set_description("third alpha")
    eps = lt.XYData([1.0, 2.0], x=[0.0, 1.0], name="eps")
    zeta = lt.CData(3.0, name="zeta", description="a_constant 100%")
    c1 = r.submit([alpha, beta], experiment_title="First run data", experiment_description="free-fall noise",
                  analysis_description="detrended series", quantity="displacement", keywords=["LPF", "noise"])
    c2 = r.submit([gamma, delta], experiment_title="Spectral set", experiment_description="spectral estimate",
                  analysis_description="welch averaged estimate", keywords="psd, LPF", reference_ids=[c1.ids[0]])
    c3 = r.submit([alpha3, eps, zeta], experiment_title="Third batch",
                  experiment_description="Ünïcødé descriptions", analysis_description="no keywords here")
    ids = {"alpha": c1.ids[0], "beta": c1.ids[1], "gamma": c2.ids[0], "delta": c2.ids[1],
           "alpha3": c3.ids[0], "eps": c3.ids[1], "zeta": c3.ids[2]}
    colls = [r.collection(c.collection_id) for c in (c1, c2, c3)]
    yield r, ids, colls
    r.close()


ALL = ["alpha", "beta", "gamma", "delta", "alpha3", "eps", "zeta"]
C1, C2, C3 = ALL[:2], ALL[2:4], ALL[4:]

QUERIES = [
    ({}, ALL),
    ({"type": "TimeSeries"}, ["alpha", "beta", "alpha3"]),
    ({"type": lt.TimeSeries}, ["alpha", "beta", "alpha3"]),
    ({"type": lt.FrequencySeries}, ["gamma"]),
    ({"type": "PZModel"}, ["delta"]),
    ({"type": lt.XYData}, ["eps"]),
    ({"type": "CData"}, ["zeta"]),
    ({"type": "SSM"}, []),
    ({"name": "alpha"}, ["alpha", "alpha3"]),
    ({"name": "beta"}, ["beta"]),
    ({"name": "alph"}, []),
    ({"name": "%"}, []),
    ({"name": "zeta", "type": "CData"}, ["zeta"]),
    ({"name": "zeta", "type": "TimeSeries"}, []),
    ({"keywords": "lpf"}, C1 + C2),
    ({"keywords": "LPF"}, C1 + C2),
    ({"keywords": " Noise "}, C1),
    ({"keywords": ["lpf", "psd"]}, C2),
    ({"keywords": ["noise", "psd"]}, []),
    ({"keywords": "ps"}, []),
    ({"keywords": "%"}, []),
    ({"text": "welch"}, C2),
    ({"text": "WELCH AVERAGED"}, C2),
    ({"text": "ünïcødé"}, C3),
    ({"text": "ÜNÏCØDÉ DESCRIPTIONS"}, C3),
    ({"text": "displacement"}, C1),
    ({"text": "alpha"}, ["alpha", "alpha3"]),
    ({"text": "third"}, C3),
    ({"text": "a_constant"}, ["zeta"]),
    ({"text": "a_c"}, ["zeta"]),
    ({"text": "a%c"}, []),
    ({"text": "100%"}, ["zeta"]),
    ({"text": "0%"}, ["zeta"]),
    ({"text": "lpf"}, C1 + C2),
    ({"text": "estimate"}, C2),
    ({"text": "nothing matches this"}, []),
    ({"type": "TimeSeries", "keywords": "lpf"}, C1),
    ({"type": "TimeSeries", "name": "alpha", "text": "third"}, ["alpha3"]),
    ({"type": "TimeSeries", "text": "batch"}, ["alpha3"]),
    ({"submitter": "definitely-nobody"}, []),
    ({"overlaps": (T0, T0)}, ["alpha"]),
    ({"overlaps": ("2016-02-29T23:59:50", "2016-02-29T23:59:59.999")}, []),
    ({"overlaps": ("2016-03-01T00:00:50", "2016-03-01T00:00:59")}, ["alpha"]),
    ({"overlaps": ("2016-03-01T00:01:00", "2016-03-01T00:01:00")}, ["alpha", "beta"]),
    ({"overlaps": ("2016-03-01T00:01:40", "2016-03-01T00:01:41")}, ["alpha", "beta"]),
    ({"overlaps": ("2016-03-01T00:01:40.5", "2016-03-01T00:02:39")}, ["beta"]),
    ({"overlaps": ("2016-03-01T00:02:40", "2016-03-01T01:00:00")}, ["beta"]),
    ({"overlaps": ("2016-03-01T00:02:40.5", "2016-03-01T23:59:59")}, []),
    ({"overlaps": ("2016-01-01T00:00:00", "2016-12-31T00:00:00")}, ["alpha", "beta", "alpha3"]),
    ({"overlaps": (datetime(2016, 3, 2, 0, 0, 5, tzinfo=UTC), datetime(2016, 3, 2, 0, 0, 5))}, ["alpha3"]),
    ({"overlaps": (Time("2016-03-02T00:00:10.5"), Time("2016-03-03"))}, []),
    ({"overlaps": (Time("2016-03-02T00:00:10"), Time("2016-03-03"))}, ["alpha3"]),
    ({"overlaps": (Time("2016-03-01T23:00:00"), Time(D2))}, ["alpha3"]),
    ({"overlaps": (T0, D2), "name": "alpha"}, ["alpha", "alpha3"]),
    ({"overlaps": (T0, D2), "type": "FrequencySeries"}, []),
]


@pytest.mark.parametrize(("kw", "want"), QUERIES, ids=[repr(k)[:60] for k, _ in QUERIES])
def test_query_exact(stock, kw, want):
    repo, ids, _ = stock
    got = [r.id for r in repo.query(**kw)]
    assert got == sorted(ids[n] for n in want), kw


@pytest.mark.parametrize(("tname", "hint"), [("TimeSerie", "did you mean 'TimeSeries'"),
                                             ("TimeSeries'; --", "did you mean 'TimeSeries'"),
                                             ("DataObject", "types: CData"), ("\0", "types: ")])
def test_query_unknown_type_is_an_error(stock, tname, hint):
    repo, _ids, _ = stock
    with pytest.raises(ParameterError, match=f"no such object type; .*{hint}"):
        repo.query(type=tname)


@pytest.mark.parametrize("limit", [10**30, 2**63])
def test_query_huge_limit_is_an_error(stock, limit):
    repo, _ids, _ = stock
    with pytest.raises(ParameterError, match="limit"):
        repo.query(limit=limit)
    assert len(repo.query(limit=2**63 - 1)) == len(repo.query(limit=None))


@pytest.mark.parametrize("limit", [1, 2, 3, 6, 7, 8, 1000, None])
def test_query_limit_is_prefix(stock, limit):
    repo, ids, _ = stock
    every = sorted(ids.values())
    assert [r.id for r in repo.query(limit=limit)] == every[:limit]
    assert [r.id for r in repo.query(type="TimeSeries", limit=limit)] == \
        sorted(ids[n] for n in ("alpha", "beta", "alpha3"))[:limit]


@pytest.mark.parametrize("which", [0, 1, 2])
def test_query_submitted_boundaries(stock, which):
    """submitted_after is inclusive, submitted_before exclusive, at the exact stored instant."""
    repo, ids, colls = stock
    groups = [C1, C2, C3]
    at = colls[which].submitted
    after = [n for g in groups[which:] for n in g]
    before = [n for g in groups[:which] for n in g]
    assert [r.id for r in repo.query(submitted_after=at)] == sorted(ids[n] for n in after)
    assert [r.id for r in repo.query(submitted_before=at)] == sorted(ids[n] for n in before)
    # as an aware datetime, an ISO string with Z, and an astropy Time
    aware = at.replace(tzinfo=UTC)
    for v in (aware, at.isoformat() + "Z", at.isoformat() + "+00:00"):
        assert [r.id for r in repo.query(submitted_after=v)] == sorted(ids[n] for n in after)
    in_one = repo.query(submitted_after=at, submitted_before=at + timedelta(microseconds=1))
    assert [r.id for r in in_one] == sorted(ids[n] for n in groups[which])
    assert repo.query(submitted_after=at, submitted_before=at) == []


def test_query_submitter_and_records(stock):
    repo, ids, colls = stock
    sub = colls[0].submitter
    assert all(c.submitter == sub for c in colls)
    assert [r.id for r in repo.query(submitter=sub)] == sorted(ids.values())
    assert repo.query(submitter=sub.upper() + "_") == []
    for c, names in zip(colls, (C1, C2, C3), strict=True):
        assert c.object_ids == tuple(ids[n] for n in names)
    assert colls[0].keywords == ("lpf", "noise") and colls[1].keywords == ("lpf", "psd")
    assert colls[2].keywords == () and colls[1].reference_ids == (str(ids["alpha"]),)
    assert colls[0].quantity == "displacement" and colls[1].quantity is None


BAD_QUERIES = [
    ({"type": 5}, "type"), ({"name": 5}, "name"), ({"name": ["alpha"]}, "name"),
    ({"submitter": 1.0}, "submitter"), ({"keywords": [5]}, "keywords"), ({"keywords": [None]}, "keywords"),
    ({"text": 5}, "text"), ({"text": b"welch"}, "text"),
    ({"limit": 0}, "limit"), ({"limit": -3}, "limit"), ({"limit": 2.5}, "limit"), ({"limit": True}, "limit"),
    ({"limit": "3"}, "limit"),
    ({"submitted_after": "yesterday"}, "submitted_after"), ({"submitted_after": 12345}, "submitted_after"),
    ({"submitted_before": "2016-13-01"}, "submitted_before"), ({"submitted_before": [2016]}, "submitted_before"),
    ({"overlaps": "2016"}, "overlaps"), ({"overlaps": (T0,)}, "overlaps"), ({"overlaps": (T0, T0, T0)}, "overlaps"),
    ({"overlaps": (D2, T0)}, "overlaps"), ({"overlaps": (True, T0)}, "overlaps"),
    ({"overlaps": ("soon", T0)}, "overlaps"), ({"overlaps": (T0, 17)}, "overlaps"), ({"overlaps": 5}, "overlaps"),
    ({"overlaps": (T0U, T0U + 1.0)}, r"overlaps\[0\]"),
]


@pytest.mark.parametrize(("kw", "field"), BAD_QUERIES, ids=[repr(k)[:50] for k, _ in BAD_QUERIES])
def test_query_bad_arguments_name_the_field(stock, kw, field):
    repo = stock[0]
    with pytest.raises(ParameterError, match=field):
        repo.query(**kw)


@pytest.mark.parametrize("field", ["type", "name", "submitter", "keywords", "text"])
@pytest.mark.parametrize("q", ["\0", "alpha\0", "' OR '1'='1", "alpha' --", "%%", "_" * 5, "\\"])
def test_hostile_strings_match_nothing_or_literally(stock, field, q):
    repo, ids, _ = stock
    if field == "type":  # no type has such a name: that is said, not an empty answer
        with pytest.raises(ParameterError, match="no such object type"):
            repo.query(type=q)
    else:
        assert repo.query(**{field: q}) == []
    assert repo.count() == len(ids)


# -- lineage and copy --------------------------------------------------------------------------------

def test_lineage_chain(scratch):
    a = lt.TimeSeries.randn(fs=2.0, nsecs=8.0, seed=21, name="lin a")
    b = (a * 2.0).set_name("lin b")
    c = (b + a).set_name("lin c")
    d = c.mean().set_name("lin d")
    other = lt.TimeSeries.zeros(fs=2.0, nsecs=8.0, name="lin other")
    scratch.submit([a, other], **INFO)
    scratch.submit([b, d], **INFO)
    scratch.submit(c, **INFO)
    expect = {a: ({"a"}, set(), {"b", "c", "d"}), b: (set(), {"a"}, {"c", "d"}),
              c: (set(), {"a", "b"}, {"d"}), d: (set(), {"a", "b", "c"}, set())}
    names = {a.uuid: "a", b.uuid: "b", c.uuid: "c", d.uuid: "d"}
    for obj, (_self, anc, desc) in expect.items():
        lin = scratch.lineage(obj.uuid)
        assert {names.get(r.uuid, r.uuid) for r in lin.ancestors} == anc, obj.name
        assert {names.get(r.uuid, r.uuid) for r in lin.descendants} == desc, obj.name
        assert lin.steps == len(obj.history)
    lo = scratch.lineage(other.uuid)
    assert lo.ancestors == () and lo.descendants == ()
    with pytest.raises(RepositoryError):
        scratch.lineage("00000000-0000-0000-0000-000000000000")


@pytest.mark.parametrize("target_backend", ["sqlite", "postgresql"])
def test_copy_across_backends(scratch, target_backend, request, tmp_path_factory):
    objs = [MAKERS[k]().set_name(f"copy {k}") for k in ("ts-sine", "pzmodel", "ssm-loop", "fs-complex")]
    res = scratch.submit(objs, **INFO, keywords=["copy"], quantity="mixed")
    with Repository(_new_url(target_backend, request, tmp_path_factory)) as other:
        out = scratch.copy_to(other, [objs[2].uuid, res.ids[0], objs[3].uuid, objs[1].uuid])
        assert other.count() == 4
        for o in objs:
            got = other.retrieve(o.uuid)
            assert got.equals(o), got.differences(o)
            assert lt.rebuild(got).equals(o)
        coll = other.collection(out[0].collection_id)
        assert coll.keywords == ("copy",) and coll.quantity == "mixed"
        assert coll.experiment_title == INFO["experiment_title"]
        assert all(not any(r.new) for r in scratch.copy_to(other, [o.uuid for o in objs]))
        assert other.count() == 4
        assert other.fsck().clean


# -- property: any combination of filters equals the same filter applied in Python ---------------------

def _model_of_stock(ids, colls):
    """Per object: type, name, keywords and the searchable texts, as submit stores them."""
    from pyltpda.repository.metadata import fold

    meta = {"alpha": ("TimeSeries", "alpha", ""), "beta": ("TimeSeries", "beta", ""),
            "gamma": ("FrequencySeries", "gamma", ""), "delta": ("PZModel", "delta", ""),
            "alpha3": ("TimeSeries", "alpha", "third alpha"), "eps": ("XYData", "eps", ""),
            "zeta": ("CData", "zeta", "a_constant 100%")}
    out = {}
    for c, names in zip(colls, (C1, C2, C3), strict=True):
        fields = [c.experiment_title, c.experiment_description, c.analysis_description, c.quantity,
                  c.additional_authors, c.additional_comments]
        coll_text = "\x1f".join(fold(v) for v in (*[v for v in fields if v], *c.keywords, *c.reference_ids))
        for n in names:
            t, name, desc = meta[n]
            out[ids[n]] = (t, name, set(c.keywords), fold(name) + "\x1f" + fold(desc), coll_text)
    return out


_FRAGMENTS = ["a", "al", "alpha", "ph", "e", "ta", "lpf", "LPF", "noise", "psd", "run", "set", "ü", "Ü",
              "_", "%", "a_c", "0%", "estimate", "x", " ", "third", "batch", "de"]


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture], max_examples=40, deadline=None)
@given(type_=st.sampled_from([None, "TimeSeries", "FrequencySeries", "PZModel", "CData", "XYData"]),
       name=st.sampled_from([None, "alpha", "beta", "zeta", "gamma", "nope"]),
       keywords=st.one_of(st.none(), st.lists(st.sampled_from(["lpf", "noise", "psd", "LPF"]), max_size=2)),
       text=st.one_of(st.none(), st.sampled_from(_FRAGMENTS)),
       limit=st.sampled_from([None, 1, 2, 5]))
def test_query_combinations_match_python_filter(stock, type_, name, keywords, text, limit):
    from pyltpda.repository.metadata import fold

    repo, ids, colls = stock
    model = _model_of_stock(ids, colls)
    want = []
    for oid, (t, n, kws, obj_text, coll_text) in sorted(model.items()):
        if type_ is not None and t != type_:
            continue
        if name is not None and n != name:
            continue
        if keywords is not None and not all(fold(k) in kws for k in keywords):
            continue
        if text is not None and fold(text) not in obj_text and fold(text) not in coll_text:
            continue
        want.append(oid)
    got = repo.query(type=type_, name=name, keywords=keywords, text=text, limit=limit)
    assert [r.id for r in got] == want[:limit]
