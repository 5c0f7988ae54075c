"""The typed method surface: one attachment mechanism, generated stubs that are current, and
a type checker that sees the methods (and catches wrong names)."""

from __future__ import annotations

import importlib.util
import inspect
import textwrap
from pathlib import Path

import numpy as np
import pytest

import pyltpda as lt
from pyltpda.history.registry import registry
from pyltpda.testing import assert_rebuilds

ROOT = Path(__file__).resolve().parents[1]


def _generator():
    spec = importlib.util.spec_from_file_location("generate_methods", ROOT / "scripts" / "generate_methods.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_generated_files_are_current():
    gen = _generator()
    names = gen.mixins_in_source()
    assert (ROOT / "src/pyltpda/_methods.py").read_text() == gen.runtime_module(names), \
        "src/pyltpda/_methods.py is stale: run `make stubs`"
    assert (ROOT / "src/pyltpda/_methods.pyi").read_text() == gen.stub_module(names), \
        "src/pyltpda/_methods.pyi is stale: run `make stubs`"


def _classes():
    seen = {}
    for op in registry().values():
        for cls_name, attribute, kind in op.attachments:
            seen.setdefault(cls_name, []).append((op, attribute, kind))
    return seen


def _all_classes():
    found, todo = {}, [lt.LTPDAObject]
    while todo:
        cls = todo.pop()
        found[cls.__name__] = cls
        todo.extend(cls.__subclasses__())
    return found


def _class(name):
    cls = _all_classes().get(name)
    assert cls is not None, name
    return cls


@pytest.mark.parametrize("cls_name", sorted(_classes()))
def test_decorated_classes_inherit_their_mixin(cls_name):
    cls = _class(cls_name)
    assert f"{cls_name}Methods" in [b.__name__ for b in cls.__bases__]


@pytest.mark.parametrize("cls_name", sorted(_classes()))
def test_attributes_are_the_declared_operations(cls_name):
    """Every declared attachment is on the class and calls its operation; no class carries an
    operation wrapper the registry did not declare (no second attachment mechanism)."""
    cls = _class(cls_name)
    declared = {attribute: (op, kind) for op, attribute, kind in _classes()[cls_name]}
    for attribute, (op, kind) in declared.items():
        value = cls.__dict__[attribute]
        func = value.__func__ if isinstance(value, staticmethod) else value
        assert (kind == "constructor") == isinstance(value, staticmethod), attribute
        if kind == "reflected":
            assert func.__name__ == attribute
        else:
            assert func.operation is op, attribute
    for attribute, value in vars(cls).items():
        func = value.__func__ if isinstance(value, staticmethod) else value
        if hasattr(func, "operation"):
            assert attribute in declared, f"{cls_name}.{attribute} is attached outside the decorator"


def test_no_class_outside_the_registry_carries_operations():
    attached = set(_classes())
    for name, cls in _all_classes().items():
        if name in attached:
            continue
        for attribute, value in vars(cls).items():
            func = value.__func__ if isinstance(value, staticmethod) else value
            assert not hasattr(func, "operation"), f"{name}.{attribute} is attached outside the decorator"


def test_stub_signatures_follow_the_operations():
    stub = (ROOT / "src/pyltpda/_methods.pyi").read_text()
    psd = inspect.signature(lt.psd)
    assert "class TimeSeriesMethods:" in stub
    assert "    def psd(self, *, " in stub
    for name in list(psd.parameters)[1:]:
        ts_part = stub.split("class TimeSeriesMethods:")[1]
        assert f"{name}: " in ts_part.split("    def psd(self, ")[1].split(")")[0]
    assert "    @staticmethod\n    def lowpass(" in stub
    assert "    def __radd__(self, other: Any) -> Any:" in stub


def test_mypy_sees_methods_and_rejects_wrong_names(tmp_path):
    api = pytest.importorskip("mypy.api")
    good = tmp_path / "good.py"
    good.write_text(textwrap.dedent("""
        import pyltpda as lt
        ts = lt.TimeSeries.randn(fs=10.0, nsecs=100.0, seed=1)
        spectrum: lt.FrequencySeries = ts.psd(navs=4)
        flt = lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0)
        y = ts.filter(flt) + ts
        model = lt.SSM.from_model(lt.PZModel(gain=1.0, poles=[1.0]))
        z = -(2.0 * ts) / ts

        class Displacement(lt.TimeSeries):
            def in_pm(self) -> float:
                return float(self.y[0]) * 1e12

        d: Displacement = Displacement([1e-12], fs=1.0, yunits="m")  # a subclass's own type
        pm: float = d.in_pm()
    """))
    bad = tmp_path / "bad.py"
    bad.write_text(textwrap.dedent("""
        import pyltpda as lt
        ts = lt.TimeSeries.randn(fs=10.0, nsecs=100.0, seed=1)
        ts.psd(nfftt=4)
        ts.no_such_method()
        lt.MIIR.lowpass(order=2, fcc=1.0, fs=10.0)
    """))
    args = ["--no-incremental", "--cache-dir", str(tmp_path / "cache"), "--config-file", str(ROOT / "pyproject.toml")]
    out, err, status = api.run([*args, str(good)])
    assert status == 0, out + err
    out, err, status = api.run([*args, str(bad)])
    assert status == 1
    assert 'Unexpected keyword argument "nfftt"' in out
    assert 'has no attribute "no_such_method"' in out
    assert 'Unexpected keyword argument "fcc"' in out


class _Displacement(lt.TimeSeries):
    def in_pm(self):
        return self.y * 1e12


class _Model(lt.PZModel):
    pass


def test_constructors_respect_subclasses(tmp_path):
    d = _Displacement([1e-12, 3e-12], fs=2.0, yunits="m", name="x1")
    assert type(d) is _Displacement and list(d.in_pm()) == [1.0, 3.0]
    derived = (d * 2).abs()
    assert type(derived) is _Displacement
    assert type(lt.rebuild(derived)) is _Displacement and lt.rebuild(derived).equals(derived)
    derived.save(tmp_path / "d.lt")
    assert type(lt.load(tmp_path / "d.lt")) is _Displacement
    m = _Model(gain=2.0, poles=[1.0])
    assert type(m) is _Model and lt.rebuild(m).equals(m)
    assert type(lt.TimeSeries([1.0], fs=1.0)) is lt.TimeSeries  # no extra step for the base


def test_operations_keep_the_subclass():
    """Results of the same kind as their input stay instances of the user's subclass, through
    every path that builds them (arithmetic, filters, resampling, segments, joins, rebuilds)."""
    rng = np.random.default_rng(5)
    d = _Displacement(rng.standard_normal(400), fs=10.0, yunits="m", name="x1")
    flt = lt.MIIR.lowpass(order=2, fc=1.0, fs=10.0)
    results = {
        "2 * d": 2 * d, "d + d": d + d, "-d": -d, "abs": abs(d),
        "filter": d.filter(flt), "filtfilt": d.filtfilt(flt), "resample": d.resample(5),
        "downsample": d.downsample(2), "detrend": d.detrend(), "pad": d.pad(before=2),
        "delay": d.delay(0.1), "diff": d.diff(), "split": d.split(samples=[0, 99])[0],
        "join": lt.join([d, d.timeshift(40.0)]),
    }
    for what, r in results.items():
        assert type(r) is _Displacement, what
    assert type(lt.rebuild(results["join"])) is _Displacement
    assert type(d.psd(navs=2)) is lt.FrequencySeries  # another kind of object: the base class


def test_mypy_checks_every_module():
    """No module of src/ is exempt from mypy (no ignore_errors override, no ratchet list)."""
    import tomllib

    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["mypy"]
    assert config["files"] == ["src"] and config["check_untyped_defs"] is True
    assert not any(o.get("ignore_errors") for o in config.get("overrides", [])), config.get("overrides")


def test_as_type_refuses_unknown_or_unrelated_types():
    ts = lt.TimeSeries([1.0], fs=1.0)
    with pytest.raises(lt.errors.ParameterError, match="type_name='NoSuchType'"):
        lt.as_type(ts, type_name="NoSuchType")
    with pytest.raises(lt.errors.ParameterError, match="not a subclass of TimeSeries"):
        lt.as_type(ts, type_name="FrequencySeries")


def test_window_objects_are_recorded_by_their_spec():
    ts = lt.TimeSeries.randn(fs=10.0, nsecs=200.0, seed=3)
    by_object = ts.psd(navs=4, win=lt.Window("Kaiser", 8, psll=150))
    by_spec = ts.psd(navs=4, win={"name": "Kaiser", "psll": 150})
    assert by_object.history.node.params["win"] == {"name": "Kaiser", "psll": 150.0}
    assert by_object.equals(by_spec) and lt.rebuild(by_object).equals(by_object)


def test_progress_is_a_display_option_not_recorded():
    ts = lt.TimeSeries.randn(fs=10.0, nsecs=200.0, seed=3)
    shown, hidden = ts.psd(navs=4, progress=True), ts.psd(navs=4, progress=False)
    assert "progress" not in shown.history.node.params
    assert shown.history.node.id == hidden.history.node.id
    assert_rebuilds(shown)
