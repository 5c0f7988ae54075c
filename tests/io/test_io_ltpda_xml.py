"""Reading LTPDA XML: the two real files LTPDA 4.0.0 wrote, files built from the format's
structure (LTPDA's attachToDom methods), hostile files, the CLI and the repository."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from astropy.time import Time

import pyltpda as lt
from pyltpda.cli.main import main
from pyltpda.errors import InvalidObjectError
from pyltpda.testing import assert_rebuilds

DATA = Path(__file__).resolve().parents[1] / "data" / "ltpda-xml"
A5 = DATA / "a5.xml"
EX1 = DATA / "example1.xml"


def file_numbers(path, tag_path):
    """Independent reading: the numbers of the element at ``tag_path`` (stdlib XML, float())."""
    root = ET.parse(path).getroot()
    elem = root.find(tag_path)
    return np.array([float(t) for t in (elem.text or "").split()])


# -- the two real files -------------------------------------------------------------------------

@pytest.mark.parametrize("path, unit, nbins, steps", [
    (A5, "Hz^-2", 5001, ["ao/ao", "ao/psd", "ao/ao", "ao/psd", "ao/times"]),
    (EX1, "Hz^-3", 154, None),
])
def test_real_files_load_with_the_numbers_of_the_file(path, unit, nbins, steps):
    s = lt.load(path)
    assert isinstance(s, lt.FrequencySeries)
    y = file_numbers(path, "ao/data/fsdata/yaxis/data")
    f = file_numbers(path, "ao/data/fsdata/xaxis/data")
    assert len(s) == nbins == y.size
    np.testing.assert_array_equal(s.y, y)          # exactly: the same decimal → binary conversion
    np.testing.assert_array_equal(s.f, f)
    assert s.yunits == lt.parse_unit(unit) and s.xunits == lt.parse_unit("Hz")
    name = ET.parse(path).getroot().find("ao/name").text
    assert s.name == name and s.uuid == ET.parse(path).getroot().find("ao").get("UUID")
    ops = [st.op for st in s.history.steps()]
    assert ops[-1] == "import_ltpda" and all(o.startswith("ltpda:") for o in ops[:-1])
    if steps is not None:
        assert [o.removeprefix("ltpda:") for o in ops[:-1]] == steps


def test_a5_metadata_and_ltpda_history_details():
    s = lt.load(A5)
    assert s.fs == 1000.0 and s.navs == 1 and s.enbw == pytest.approx(0.15, rel=1e-15)
    assert s.dy is None                              # ddata 0x0: one segment, no uncertainty
    steps = s.history.steps()
    psd = steps[1]
    assert psd.op == "ltpda:ao/psd" and psd.parents == (0,)
    assert psd.params["NFFT"] == 10000.0 and psd.params["DROP WINDOW SAMPLES"] is True
    assert psd.params["WIN"]["type"] == "Hanning" and psd.params["WIN"]["skip"] == 0.0
    gen = steps[0]
    # LTPDA's MATLAB expression is kept as text, never evaluated
    assert gen.params["TSFCN"] == "sin(2*pi*7.433*t) + randn(size(t))"
    seed = float(ET.parse(A5).getroot().find("historyRoot/history/plistUsed/param/val/struct/Seed").text)
    assert gen.params["XUNITS"] == "s" and gen.params["RAND_STREAM"]["Seed"] == seed
    uuids = {h.get("UUID") for h in ET.parse(A5).getroot().iter("history")}
    assert {st.node_id for st in steps[:-1]} == uuids
    assert steps[4].op == "ltpda:ao/times" and steps[4].parents == (1, 3)
    assert steps[5].parents == (4,) and re.match(r"\d{4}-\d\d-\d\dT", steps[1].time)
    assert "ltpda:ao/psd" in s.history.to_dot()


def test_example1_dy_enbw_navs():
    s = lt.load(EX1)
    dy = file_numbers(EX1, "ao/data/fsdata/yaxis/ddata")
    enbw = file_numbers(EX1, "ao/data/fsdata/enbw")
    np.testing.assert_array_equal(s.dy, dy)
    np.testing.assert_array_equal(s.enbw, enbw)
    assert s.navs is None                            # LTPDA writes NaN for lpsd spectra


def test_pyltpda_info_shows_the_ltpda_history(capsys):
    assert main(["info", str(EX1)]) == 0
    out = capsys.readouterr().out
    assert "ltpda:ao/lpsd" in out and "ltpda:ao/plus" in out and "import_ltpda" in out
    assert "TSFCN='randn(size(t))'" in out and "history (15 steps)" in out


def test_rebuild_native_file_and_script_start_from_the_imported_data(tmp_path):
    from pyltpda.testing import assert_replays

    s = lt.load(EX1)
    assert_replays(s, tmp_path)        # rebuild, native file, script in a fresh process, repository
    s.save(tmp_path / "s.lt")
    back = lt.load(tmp_path / "s.lt")
    assert [x.op for x in back.history.steps()] == [x.op for x in s.history.steps()]
    script = s.history.to_script()
    assert "lt.io.import_ltpda(" in script and "randn(size(t))" in script  # inert text only


def test_cli_import_and_repository_submit(tmp_path, capsys):
    out = tmp_path / "both.lt"
    assert main(["import-ltpda", str(A5), str(EX1), "-o", str(out)]) == 0
    objs = lt.load_all(out)
    assert [o.name for o in objs] == [lt.load(A5).name, lt.load(EX1).name]
    assert objs[1].equals(lt.load(EX1))
    from pyltpda.repository import Repository

    url = f"sqlite:///{tmp_path / 'repo.db'}"
    Repository.init(url).close()
    capsys.readouterr()
    code = main(["repo", "submit", str(A5), "--repo", url, "--title", "ltpda import",
                 "--experiment", "LTPDA XML straight in", "--analysis", "psd product from LTPDA"])
    assert code == 0, capsys.readouterr().err
    uid = lt.load(A5).uuid
    assert main(["repo", "get", uid, "-o", str(tmp_path / "got.lt"), "--repo", url]) == 0
    assert lt.load(tmp_path / "got.lt").equals(lt.load(A5))


# -- files built from the format's structure --------------------------------------------------

def unit_xml(strs, exps, vals, int8=True):
    s = "{" + ", ".join(f"'{x}'" for x in strs) + "}"
    e = "[" + " ".join(f"{x:g}" for x in exps) + "]"
    v = ("int8([" + " ".join(str(x) for x in vals) + "])") if int8 else \
        ("[" + " ".join(f"{x:g}" for x in vals) + "]")
    return f'<units><unit exps="{e}" shape="1x1" strs="{s}" vals="{v}"/></units>'


def num_xml(tag, arr, *, rows=None):
    """LTPDA's attachNumberToDom layouts: scalar, short vector, long doubleVector, literal."""
    a = np.atleast_1d(np.asarray(arr))
    shape = f"{a.size}x1" if a.ndim == 1 else f"{a.shape[0]}x{a.shape[1]}"
    if a.size == 0:
        return f'<{tag} shape="0x0" type="double"/>'
    if np.iscomplexobj(a):
        txt = "[" + " ".join(f"{v.real:.17g}{v.imag:+.17g}i" for v in a.reshape(-1)) + "]"
        return f'<{tag} shape="{shape}" type="double">{txt}</{tag}>'
    if a.ndim == 2 and min(a.shape) > 1:
        txt = "[" + ";".join(" ".join(f"{v:.17g}" for v in r) for r in a) + "]"
        return f'<{tag} shape="{shape}" type="double">{txt}</{tag}>'
    if rows is None:
        vals = " ".join(f"{v:.17g}" for v in a.reshape(-1))
        return f'<{tag} shape="{shape}" type="double">{vals}</{tag}>'
    parts = "".join(f'<doubleVector type="double">{" ".join(f"{v:.17g}" for v in a[i:i + rows])}'
                    f"</doubleVector>" for i in range(0, a.size, rows))
    return (f'<{tag} shape="{shape}" type="doubleVector"><realData shape="{shape}" '
            f'type="doubleVector">{parts}</realData></{tag}>')


def hist(uuid, method="ao", cls="ao", params="", inputs=""):
    inh = f'<inhists UUID="{inputs}"/>' if inputs else ""
    return (f'<history UUID="{uuid}" context="{{}}" creator="#me#1.2.3.4#host#GLNXA64#4.0.0#dummy" '
            f'methodInfo="#{method}#{cls}#Signal Processing#abc#[1 -1 1 -1]#false#dummy##ltpda" '
            f'methodInvars="{{\'a1\'}}" objectClass="{cls}" proctime="1500000000123" shape="1x1">'
            f'<plistUsed UUID="" shape="1x1">{params}</plistUsed>{inh}</history>')


def doc(objects, history=""):
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<ltpda_object ltpda_version="4.0.0">'
            f"<historyRoot>{history}</historyRoot>{objects}</ltpda_object>")


def ao(uuid, data, name="a", description=""):
    desc = f'<description shape="1x{len(description)}">{description}</description>' if description else ""
    return (f'<ao UUID="{uuid}" shape="1x1"><name shape="1x{len(name)}">{name}</name>{desc}'
            f'<hist hist_UUID="{uuid}"/><data>{data}</data></ao>')


def write(tmp_path, text, name="x.xml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_even_tsdata_long_vector_t0_toffset_prefixed_units(tmp_path):
    rng = np.random.default_rng(3)
    y = rng.normal(size=120_007)                    # > 50000: LTPDA's doubleVector rows
    dy = np.full(y.size, 0.25)
    t0_ms, toffset_ms = 1_234_567_890_250, 1500.0   # t0 as stored = t0 + toffset
    data = ('<tsdata shape="1x1"><yaxis name="y">' + num_xml("data", y, rows=50_000)
            + num_xml("ddata", dy, rows=50_000) + unit_xml(["m", "Hz"], [2, -0.5], [-12, 0])
            + '</yaxis><xaxis name="x"><data shape="0x0" type="double"/><ddata shape="0x0" type="double"/>'
            + unit_xml(["s"], [1], [0]) + f'</xaxis><t0><time shape="1x1" utc_epoch_milli="{t0_ms}"/></t0>'
            + num_xml("toffset", toffset_ms) + num_xml("fs", 16.0) + num_xml("nsecs", y.size / 16.0)
            + "</tsdata>")
    p = write(tmp_path, doc(ao("u-1", data, name="IFO.x12", description="line1(NL)line2"),
                            hist("u-1", params='<param key="\'FS\'" shape="1x1"><val shape="1x1" '
                                 'type="double">16</val></param>')))
    ts = lt.load(p)
    assert isinstance(ts, lt.TimeSeries) and ts.fs == 16.0 and len(ts) == y.size
    np.testing.assert_array_equal(ts.y, y)
    np.testing.assert_array_equal(ts.dy, dy)
    assert ts.yunits == lt.parse_unit("pm^2 Hz^-1/2")
    assert ts.name == "IFO.x12" and ts.description == "line1\nline2"
    # LTPDA: t0 = stored t0 − toffset; the first sample is at t0 + toffset
    assert ts.toffset == 1.5
    first = Time(t0_ms // 1000, (t0_ms % 1000) / 1000, format="unix", scale="utc")
    assert abs((ts.t0 + ts.toffset * lt.parse_unit("s") - first).to_value("s")) < 1e-6
    assert abs((ts.t0 - Time(1_234_567_888.75, format="unix", scale="utc")).to_value("s")) < 1e-6
    assert_rebuilds(ts)


def test_uneven_tsdata_xydata_cdata_complex_and_old_prefixes(tmp_path):
    x = np.array([0.0, 0.1, 0.35, 0.4])
    ts_data = ('<tsdata shape="1x1"><yaxis name="y">' + num_xml("data", [1.0, 2.0, 3.0, 4.0])
               + '<ddata shape="0x0" type="double"/>' + unit_xml(["V"], [1], [1000], int8=False)
               + '</yaxis><xaxis name="x">' + num_xml("data", x) + '<ddata shape="0x0" type="double"/>'
               + unit_xml(["s"], [1], [0]) + '</xaxis><t0><time shape="1x1" utc_epoch_milli="0"/></t0>'
               + num_xml("toffset", 2000.0) + num_xml("fs", np.nan) + "</tsdata>")
    xy_data = ('<xydata shape="1x1"><yaxis name="y">' + num_xml("data", [5.0, 6.0]) + num_xml("ddata", [0.5])
               + unit_xml(["N"], [1], [0]) + '</yaxis><xaxis name="x">' + num_xml("data", [1.0, 3.0])
               + '<ddata shape="0x0" type="double"/>' + unit_xml(["K"], [1], [-3]) + "</xaxis></xydata>")
    c = np.array([1 + 2j, 3 - 4.5j])
    c_data = ('<cdata shape="1x1"><yaxis name="y">' + num_xml("data", c) + '<ddata shape="0x0" type="double"/>'
              + unit_xml(["rad"], [1], [0]) + "</yaxis></cdata>")
    p = write(tmp_path, doc(ao("u-1", ts_data) + ao("u-2", xy_data, name="b") + ao("u-3", c_data, name="c")))
    a, b, cc = lt.load(p)
    np.testing.assert_allclose(a.x, x + 2.0)         # LTPDA adds toffset (ms) to the stored x
    assert a.fs is None and a.yunits == lt.parse_unit("kV")   # old files: vals = prefix factor
    assert isinstance(b, lt.XYData) and b.xunits == lt.parse_unit("mK")
    np.testing.assert_array_equal(b.dy, [0.5, 0.5])  # a scalar dy applies to every value
    assert isinstance(cc, lt.CData) and cc.yunits == lt.parse_unit("rad")
    np.testing.assert_array_equal(cc.y, c)
    for o in (a, b, cc):
        assert_rebuilds(o)


def test_models_pzmodel_rational_parfrac_miir_ssm(tmp_path):
    tf_units = unit_xml(["V"], [1], [0]).replace("units>", "iunits>") + \
        unit_xml(["m"], [1], [0]).replace("units>", "ounits>")
    pzm = (f'<pzmodel UUID="m-1" shape="1x1"><name shape="1x2">pz</name>{tf_units}'
           '<poles><pz shape="1x2" f="1" q="NaN"/><pz shape="1x2" f="10" q="3"/></poles>'
           '<zeros><pz shape="1x1" f="5" q="NaN"/></zeros>'
           + num_xml("gain", 2.5) + num_xml("delay", 0.01) + "</pzmodel>")
    rat = (f'<rational UUID="m-2" shape="1x1"><name shape="1x1">r</name>{tf_units}'
           + num_xml("num", [1.0, 2.0]) + num_xml("den", [1.0, 3.0, 2.0]) + "</rational>")
    pf = (f'<parfrac UUID="m-3" shape="1x1"><name shape="1x1">p</name>{tf_units}'
          + num_xml("res", [1.0, 2.0]) + num_xml("poles", [-1.0, -2.0]) + num_xml("pmul", [1.0, 1.0])
          + num_xml("dir", [0.5]) + "</parfrac>")
    iir = (f'<miir UUID="m-4" shape="1x1"><name shape="1x1">f</name>{tf_units}' + num_xml("fs", 10.0)
           + num_xml("a", [0.2, 0.2]) + num_xml("histout", [0.0]) + num_xml("b", [1.0, -0.6])
           + num_xml("histin", [0.0]) + "</miir>")

    def block(name, ports):
        ps = "".join(f'<ssmport shape="1x{len(ports)}"><name shape="1x1">{n}</name>'
                     f'{unit_xml([u], [1], [0])}</ssmport>' for n, u in ports)
        return f'<ssmblock shape="1x1"><name shape="1x1">{name}</name><ports>{ps}</ports></ssmblock>'

    def cell(tag, m):
        inner = num_xml("cell", np.asarray(m, dtype=float)).replace("<cell ", '<cell cellShape="1x1" ')
        return f'<{tag} cellShape="1x1" type="cell">{inner}</{tag}>'

    ssm = ('<ssm UUID="m-5" shape="1x1"><name shape="1x1">s</name>'
           + cell("amats", [[0.0, 1.0], [-4.0, -0.4]]) + cell("bmats", [[0.0], [1.0]])
           + cell("cmats", [[1.0, 0.0]]) + cell("dmats", [[0.0]]) + num_xml("timestep", 0.0)
           + f"<inputs>{block('F', [('f', 'N')])}</inputs>"
           + f"<states>{block('TM', [('x', 'm'), ('v', 'm')])}</states>"
           + f"<outputs>{block('POS', [('x', 'm')])}</outputs></ssm>")
    objs = lt.load(write(tmp_path, doc(pzm + rat + pf + iir + ssm)))
    m, r, p, f, s = objs
    ref = lt.PZModel(gain=2.5, poles=[1.0, (10.0, 3.0)], zeros=[5.0], delay=0.01, iunits="V", ounits="m")
    np.testing.assert_allclose(m.resp([0.3, 7.0]).y, ref.resp([0.3, 7.0]).y, rtol=1e-14)
    np.testing.assert_allclose(r.resp([0.3]).y, lt.Rational([1.0, 2.0], [1.0, 3.0, 2.0]).resp([0.3]).y)
    np.testing.assert_allclose(p.resp([0.3]).y, lt.ParFrac([1.0, 2.0], [-1.0, -2.0], [0.5]).resp([0.3]).y)
    # LTPDA's miir.a is the numerator: H(z) = 0.2 (1 + z⁻¹) / (1 − 0.6 z⁻¹)
    np.testing.assert_allclose(f.resp([0.0]).y, [0.4 / 0.4])
    assert m.units == lt.parse_unit("m V^-1") and f.fs == 10.0
    assert s.input_names == ("F.f",) and s.output_names == ("POS.x",) and s.nstates == 2
    np.testing.assert_array_equal(s.A, [[0.0, 1.0], [-4.0, -0.4]])
    for o in objs:
        assert_rebuilds(o)


# -- hostile and broken files --------------------------------------------------------------------

def bad(tmp_path, text, match):
    with pytest.raises(InvalidObjectError, match=match):
        lt.load(write(tmp_path, text))


def test_entity_expansion_and_external_entities_are_refused(tmp_path):
    laughs = ('<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
              + "".join(f'<!ENTITY lol{i} "{("&lol" + str(i - 1) + ";") * 10 if i > 1 else "&lol;" * 10}">'
                        for i in range(1, 10))
              + ']><ltpda_object>&lol9;</ltpda_object>')
    bad(tmp_path, laughs, "refused")
    ext = ('<?xml version="1.0"?><!DOCTYPE x [<!ENTITY e SYSTEM "file:///etc/passwd">]>'
           "<ltpda_object>&e;</ltpda_object>")
    bad(tmp_path, ext, "refused")


def test_deep_nesting_huge_shapes_wrong_counts_and_garbage(tmp_path):
    bad(tmp_path, "<ltpda_object>" + "<a>" * 200 + "</a>" * 200 + "</ltpda_object>", "nested deeper")
    ts = ('<tsdata shape="1x1"><yaxis name="y">{data}<ddata shape="0x0" type="double"/></yaxis>'
          '<xaxis name="x"><data shape="0x0" type="double"/></xaxis>'
          + num_xml("toffset", 0.0) + num_xml("fs", 1.0) + "</tsdata>")
    huge = '<data shape="99999999999x99999" type="double">1 2 3</data>'
    bad(tmp_path, doc(ao("u", ts.format(data=huge))), "larger than any")
    wrong = '<data shape="5x1" type="double">1 2 3</data>'
    bad(tmp_path, doc(ao("u", ts.format(data=wrong))), "declares 5 values, the data hold 3")
    garbage = '<data shape="3x1" type="double">1 exec(x) 3</data>'
    bad(tmp_path, doc(ao("u", ts.format(data=garbage))), "not a number")
    bad(tmp_path, "<ltpda_object><ao", "not well-formed")
    bad(tmp_path, "<other/>", "not <ltpda_object>")
    bad(tmp_path, doc('<plist shape="1x1"/>'), "not supported")
