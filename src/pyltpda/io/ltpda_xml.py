"""Reading LTPDA's XML files (``save(a, 'x.xml')`` in LTPDA, and its repository's objects).

:func:`read_ltpda_xml` turns every object of an ``<ltpda_object>`` file into a
pyltpda object: analysis objects (``ao``) with ``tsdata`` → :class:`TimeSeries`,
``fsdata`` → :class:`FrequencySeries`, ``xydata`` → :class:`XYData`, ``cdata``
→ :class:`CData`; ``pzmodel`` → :class:`PZModel`, ``rational`` →
:class:`Rational`, ``parfrac`` → :class:`ParFrac`, ``miir`` → :class:`MIIR`
and numeric ``ssm`` → :class:`SSM`.  Data, units (LTPDA's encoding: symbols,
exponents, SI prefixes), uncertainties, ``t0``/``toffset``, ``fs``, ``navs``,
``enbw``, name and description are kept exactly.

Each object's history is one recorded step, ``import_ltpda``, whose
parameters are the imported data (stored by hash like any recorded array) and
the LTPDA history DAG as inert metadata: every LTPDA step with its method,
class, parameters, UUID, time and inputs.  Nothing of it is executed or
evaluated — LTPDA stores MATLAB expressions such as ``randn(size(t))`` and
they stay strings.  ``history.steps()``, ``to_dot()`` and ``pyltpda info``
list the LTPDA steps before the import; :func:`pyltpda.rebuild` starts from
the imported data.

Hostile files are refused with :class:`~pyltpda.io._ltpda_dom.XMLError`
(an :class:`~pyltpda.errors.InvalidObjectError`): DTDs and entities (billion
laughs, external entities), deep nesting, declared shapes that do not match
the numbers present or exceed any real object.
"""

from __future__ import annotations

import hashlib
import os
import stat
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any
from xml.etree.ElementTree import Element

import numpy as np
from astropy.time import Time, TimeDelta

from pyltpda.errors import ParameterError
from pyltpda.history.registry import operation
from pyltpda.io import _ltpda_dom as D
from pyltpda.io._ltpda_units import to_astropy
from pyltpda.objects.base import LTPDAObject
from pyltpda.units import format_unit

__all__ = ["import_ltpda", "is_ltpda_xml", "ltpda_steps", "read_ltpda_xml"]

XMLError = D.XMLError

#: Most LTPDA history steps kept for one object.
MAX_HISTORY = 100_000

_OBJECT_TAGS = ("ao", "pzmodel", "rational", "parfrac", "miir", "ssm")


# -- public entry points -------------------------------------------------------------------------

def is_ltpda_xml(path: str | os.PathLike[str]) -> bool:
    """True when ``path`` looks like an XML file (a ``.xml`` name or an XML declaration)."""
    p = Path(path)
    if p.suffix.lower() == ".xml":
        return True
    try:
        # O_NONBLOCK and a regular-file check: peeking must never wait on a named pipe
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except (OSError, ValueError):
        return False
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return False
        head = os.read(fd, 256).lstrip(b"\xef\xbb\xbf \t\r\n")
    except OSError:
        return False
    finally:
        os.close(fd)
    return head.startswith((b"<?xml", b"<ltpda_object"))


def read_ltpda_xml(path: str | os.PathLike[str]) -> list[LTPDAObject]:
    """Every object stored in the LTPDA XML file ``path``, as pyltpda objects.

    Parameters
    ----------
    path : str or path-like
        An XML file written by LTPDA (``<ltpda_object>``).

    Returns
    -------
    list of LTPDAObject
        In file order; each with an ``import_ltpda`` history step holding the
        LTPDA history.

    Raises
    ------
    InvalidObjectError
        For malformed or hostile files and layouts this reader does not know.

    Examples
    --------
    >>> import pyltpda as lt, pathlib
    >>> p = pathlib.Path(lt.__file__).parents[2] / "tests/data/ltpda-xml/a5.xml"
    >>> if p.exists():
    ...     s = lt.io.read_ltpda_xml(p)[0]
    ...     assert s.yunits == lt.parse_unit("Hz^-2")
    """
    p = Path(path)
    digest = hashlib.sha256()
    with open(p, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    with open(p, "rb") as fh:
        root = D.parse(fh, p.name)
    source = {"file": p.name, "sha256": digest.hexdigest()}
    return _objects(root, source, p.name)


def load_ltpda_xml(path: str | os.PathLike[str]) -> Any:
    """The object of ``path`` if it holds one, else the list (as :func:`pyltpda.load`)."""
    objs = read_ltpda_xml(path)
    return objs[0] if len(objs) == 1 else objs


# -- the recorded import ---------------------------------------------------------------------------

_KINDS = ("TimeSeries", "FrequencySeries", "XYData", "CData", "PZModel", "Rational", "ParFrac",
          "MIIR", "SSM")


@operation("import_ltpda", category="io", script="function:lt.io.import_ltpda")
def import_ltpda(*, kind: str, data: Mapping[str, Any], ltpda: Mapping[str, Any],
                 source: Mapping[str, Any]) -> LTPDAObject:
    """An object imported from an LTPDA XML file (the step :func:`read_ltpda_xml` records).

    Replaying it rebuilds the object from the recorded data; the LTPDA history
    is inert metadata and is never run.

    Parameters
    ----------
    kind : str
        The pyltpda class: ``"TimeSeries"``, ``"FrequencySeries"``, ``"XYData"``,
        ``"CData"``, ``"PZModel"``, ``"Rational"``, ``"ParFrac"``, ``"MIIR"``, ``"SSM"``.
    data : dict
        The object's data and metadata as read (arrays, units as strings, t0).
    ltpda : dict
        LTPDA's description: class, UUID, version and ``history`` (the DAG,
        parents first; each step a dict with ``uuid``, ``method``, ``class``,
        ``params``, ``inputs``, ``time``).
    source : dict
        The file name and its SHA-256.

    Returns
    -------
    LTPDAObject

    Examples
    --------
    >>> import pyltpda as lt, numpy as np
    >>> c = lt.io.import_ltpda(kind="CData", data={"y": np.array([1.0, 2.0]), "yunits": "m"},
    ...                        ltpda={"class": "ao", "history": []}, source={"file": "-"})
    >>> c.y, c.yunits
    (array([1., 2.]), Unit("m"))
    """
    if kind not in _KINDS:
        raise ParameterError(f"import_ltpda: kind={kind!r} must be one of {', '.join(_KINDS)}")
    d = dict(data)
    name, description = str(d.pop("name", "")), str(d.pop("description", ""))
    info = {"ltpda_class": str(ltpda.get("class", "")), "ltpda_uuid": str(ltpda.get("uuid", ""))}
    return _BUILDERS[kind](d, name, description, info)


def _ts(d: dict[str, Any], name: str, description: str, info: dict[str, Any]) -> LTPDAObject:
    from pyltpda.objects.timeseries import TimeSeries

    return TimeSeries._build(d["y"], fs=d.get("fs"), x=d.get("x"), t0=d.get("t0"),
                             toffset=float(d.get("toffset", 0.0)), yunits=d.get("yunits", ""),
                             dy=d.get("dy"), name=name, description=description, procinfo=info)


def _fs(d: dict[str, Any], name: str, description: str, info: dict[str, Any]) -> LTPDAObject:
    from pyltpda.objects.frequencyseries import FrequencySeries

    if "t0" in d:
        info["ltpda_t0"] = d["t0"]
    return FrequencySeries._build(d["y"], f=d["f"], yunits=d.get("yunits", ""), fs=d.get("fs"),
                                  dy=d.get("dy"), enbw=d.get("enbw"), navs=d.get("navs"), name=name,
                                  description=description, procinfo=info)


def _xy(d: dict[str, Any], name: str, description: str, info: dict[str, Any]) -> LTPDAObject:
    from pyltpda.objects.xydata import XYData

    return XYData._build(d["y"], x=d["x"], xunits=d.get("xunits", ""), yunits=d.get("yunits", ""),
                         dy=d.get("dy"), name=name, description=description, procinfo=info)


def _c(d: dict[str, Any], name: str, description: str, info: dict[str, Any]) -> LTPDAObject:
    from pyltpda.objects.cdata import CData

    return CData._build(d["y"], yunits=d.get("yunits", ""), dy=d.get("dy"), name=name,
                        description=description, procinfo=info)


def _model(kind: str) -> Callable[[dict[str, Any], str, str, dict[str, Any]], LTPDAObject]:
    def build(d: dict[str, Any], name: str, description: str, info: dict[str, Any]) -> LTPDAObject:
        from pyltpda.filters.miir import MIIR
        from pyltpda.models.pzmodel import PZModel
        from pyltpda.models.rational import ParFrac, Rational

        common = {"iunits": d.get("iunits", ""), "ounits": d.get("ounits", ""), "name": name,
                  "description": description}
        if kind == "PZModel":
            obj: LTPDAObject = PZModel(gain=float(d["gain"]), poles=_roots(d["poles"]),
                                       zeros=_roots(d["zeros"]), delay=float(d.get("delay", 0.0)),
                                       **common)
        elif kind == "Rational":
            obj = Rational(d["num"], d["den"], delay=float(d.get("delay", 0.0)), **common)
        elif kind == "ParFrac":
            obj = ParFrac(d["residues"], d["poles"], d.get("direct", np.zeros(0)),
                          delay=float(d.get("delay", 0.0)), **common)
        elif kind == "MIIR":
            # LTPDA's miir.a is the numerator and miir.b the denominator (scipy's b and a)
            obj = MIIR(b=d["num"], a=d["den"], fs=float(d["fs"]), **common)
        else:
            from pyltpda.ssm.blocks import Block
            from pyltpda.ssm.model import SSM

            blocks = {k: [Block(b["name"], [(p["name"], p["units"], p["description"]) for p in b["ports"]],
                                b.get("description", "")) for b in d[k]]
                      for k in ("inputs", "states", "outputs")}
            obj = SSM(d["A"], d["B"], d["C"], d["D"], timestep=float(d["timestep"]), name=name,
                      description=description, **blocks)
        return obj._copy(procinfo=info)
    return build


def _roots(spec: Any) -> list[Any]:
    out: list[Any] = []
    for item in spec:
        if isinstance(item, list | tuple):
            out.append((float(item[0]), float(item[1])))
        else:
            out.append(float(item))
    return out


_BUILDERS: dict[str, Callable[[dict[str, Any], str, str, dict[str, Any]], LTPDAObject]] = {
    "TimeSeries": _ts, "FrequencySeries": _fs, "XYData": _xy, "CData": _c,
    **{k: _model(k) for k in ("PZModel", "Rational", "ParFrac", "MIIR", "SSM")},
}


# -- from elements to recorded values ------------------------------------------------------------

def _objects(root: Element, source: dict[str, Any], fname: str) -> list[LTPDAObject]:
    version = root.get("ltpda_version", "")
    histories: dict[str, dict[str, Any]] = {}
    out: list[LTPDAObject] = []
    for elem in root:
        if elem.tag == "historyRoot":
            for h in D.children(elem, "history"):
                node = _history_node(h, fname)
                histories[node["uuid"]] = node
                if len(histories) > MAX_HISTORY:
                    raise XMLError(f"LTPDA XML {fname}: more than {MAX_HISTORY} history steps: refused")
        elif elem.tag in _OBJECT_TAGS:
            if D.shape_of(elem, f"{fname} <{elem.tag}>") in ((0, 0), (1, 0), (0, 1)):
                continue
            kind, data = _read_object(elem, f"{fname} <{elem.tag}>")
            hist = D.child(elem, "hist")
            root_uuid = hist.get("hist_UUID", "") if hist is not None else ""
            ltpda = {"class": elem.tag, "uuid": elem.get("UUID", ""), "version": version,
                     "history": _subgraph(histories, root_uuid), "root": root_uuid}
            obj = import_ltpda(kind=kind, data=data, ltpda=ltpda, source=source)
            uid = elem.get("UUID", "")
            if 0 < len(uid) <= 64:  # the object keeps LTPDA's identity
                object.__setattr__(obj, "_uuid", uid)
            out.append(obj)
        elif elem.tag in ("plist", "collection", "smodel", "mfir", "filterbank", "pest", "timespan",
                          "matrix", "mfh"):
            raise XMLError(f"LTPDA XML {fname}: objects of class {elem.tag!r} are not supported "
                           f"(readable: {', '.join(_OBJECT_TAGS)})")
        else:
            raise XMLError(f"LTPDA XML {fname}: unexpected element <{elem.tag}> in <ltpda_object>")
    if not out:
        raise XMLError(f"LTPDA XML {fname}: no object found")
    return out


def _subgraph(histories: Mapping[str, dict[str, Any]], root: str) -> list[dict[str, Any]]:
    """The steps reachable from ``root``, parents before children (iterative)."""
    if not root or root not in histories:
        return []
    seen: dict[str, bool] = {}
    order: list[dict[str, Any]] = []
    stack: list[tuple[str, bool]] = [(root, False)]
    while stack:
        uid, expanded = stack.pop()
        if expanded:
            order.append(histories[uid])
            continue
        if uid in seen:
            continue
        seen[uid] = True
        stack.append((uid, True))
        for p in reversed(histories[uid]["inputs"]):
            if p in histories and p not in seen:
                stack.append((p, False))
    return order


def _time_of(elem: Element | None, where: str) -> Time | None:
    """An LTPDA ``time`` (``<time utc_epoch_milli=…/>``, milliseconds since 1970 UTC)."""
    if elem is None:
        return None
    t = elem if elem.tag == "time" else D.child(elem, "time")
    if t is None:
        return None
    text = (t.get("utc_epoch_milli") or "").strip()
    try:
        ms = int(text)
    except ValueError:
        try:
            ms_f = float(text)
        except ValueError:
            raise XMLError(f"LTPDA XML {where}: utc_epoch_milli={text!r} is not a number") from None
        return Time(ms_f / 1000.0, format="unix", scale="utc")
    return Time(float(ms // 1000), (ms % 1000) / 1000.0, format="unix", scale="utc")


def _flat(arr: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(arr.reshape(-1))


def _vector(axis: Element | None, where: str) -> tuple[np.ndarray, np.ndarray | None, str, list[str]]:
    """(data, ddata or None, unit string, dropped LTPDA units) of an ``xaxis``/``yaxis``."""
    if axis is None:
        return np.zeros(0), None, "", []
    data = _flat(D.numbers(D.child(axis, "data"), f"{where} data"))
    ddata_el = D.child(axis, "ddata")
    ddata = _flat(D.numbers(ddata_el, f"{where} ddata")) if ddata_el is not None else np.zeros(0)
    unit, dropped = to_astropy(D.unit_factors(D.child(axis, "units")))
    return data, (ddata if ddata.size else None), format_unit(unit), dropped


def _scalar(elem: Element | None, where: str) -> float | None:
    if elem is None:
        return None
    arr = D.numbers(elem, where)
    if arr.size == 0:
        return None
    if arr.size != 1:
        raise XMLError(f"LTPDA XML {where}: expected one number, got {arr.size}")
    v = float(np.real(arr.reshape(-1)[0]))
    return None if np.isnan(v) else v


def _dy(dy: np.ndarray | None, n: int, where: str) -> np.ndarray | None:
    if dy is None:
        return None
    if dy.size == 1 and n != 1:
        return np.full(n, float(dy[0]))
    if dy.size != n:
        raise XMLError(f"LTPDA XML {where}: {dy.size} uncertainties for {n} values")
    return dy


def _read_object(elem: Element, where: str) -> tuple[str, dict[str, Any]]:
    data: dict[str, Any] = {"name": D.string_of(D.child(elem, "name")),
                            "description": D.string_of(D.child(elem, "description"))}
    if elem.tag == "ao":
        holder = D.child(elem, "data")
        if holder is None or not len(holder):
            raise XMLError(f"LTPDA XML {where}: the ao has no data")
        d = holder[0]
        kind = {"tsdata": "TimeSeries", "fsdata": "FrequencySeries", "xydata": "XYData",
                "cdata": "CData"}.get(d.tag)
        if kind is None:
            raise XMLError(f"LTPDA XML {where}: data of class {d.tag!r} is not supported "
                           "(tsdata, fsdata, xydata, cdata)")
        w = f"{where} <{d.tag}>"
        y, dy, yunits, dropped = _vector(D.child(d, "yaxis"), f"{w} yaxis")
        if D.child(d, "yaxis") is None and (D.child(d, "y") is not None):
            raise XMLError(f"{w}: the pre-2.3 layout (<y>, <x>) is not supported")
        data.update(y=y, yunits=yunits, dy=_dy(dy, y.size, w))
        x, _dx, xunits, dropped_x = _vector(D.child(d, "xaxis"), f"{w} xaxis")
        if dropped or dropped_x:
            data["ltpda_units_dropped"] = dropped + dropped_x
        if kind == "TimeSeries":
            fs = _scalar(D.child(d, "fs"), f"{w} fs")
            toffset_ms = _scalar(D.child(d, "toffset"), f"{w} toffset") or 0.0
            saved_t0 = _time_of(D.child(d, "t0"), f"{w} t0")
            t0 = saved_t0 if saved_t0 is not None else Time("1970-01-01T00:00:00", scale="utc")
            # LTPDA writes t0 + toffset and subtracts toffset (ms) again when loading
            data["t0"] = t0 - TimeDelta(toffset_ms / 1000.0, format="sec") if toffset_ms else t0
            data["toffset"] = toffset_ms / 1000.0
            if x.size:
                if x.size != y.size:
                    raise XMLError(f"LTPDA XML {w}: {x.size} times for {y.size} samples")
                # LTPDA's stored x excludes toffset (getX adds it)
                data["x"] = x + toffset_ms / 1000.0
                data["toffset"] = 0.0
            else:
                if fs is None or not fs > 0:
                    raise XMLError(f"LTPDA XML {w}: an evenly sampled series needs fs > 0 (fs={fs!r})")
                data["fs"] = fs
        elif kind == "FrequencySeries":
            if x.size != y.size:
                raise XMLError(f"LTPDA XML {w}: {x.size} frequencies for {y.size} values")
            data["f"] = x
            data["fs"] = _scalar(D.child(d, "fs"), f"{w} fs")
            navs = D.numbers(D.child(d, "navs"), f"{w} navs") if D.child(d, "navs") is not None \
                else np.zeros(0)
            if navs.size == 1 and np.isfinite(navs.reshape(-1)[0]):
                data["navs"] = round(float(navs.reshape(-1)[0]))
            elif navs.size == y.size and np.all(np.isfinite(navs)):
                data["navs"] = _flat(navs).astype(np.int64)
            enbw = D.numbers(D.child(d, "enbw"), f"{w} enbw") if D.child(d, "enbw") is not None \
                else np.zeros(0)
            if enbw.size == 1:
                data["enbw"] = float(enbw.reshape(-1)[0])
            elif enbw.size == y.size:
                data["enbw"] = _flat(enbw)
            t0 = _time_of(D.child(d, "t0"), f"{w} t0")
            if t0 is not None:
                data["t0"] = t0
        elif kind == "XYData":
            if x.size != y.size:
                raise XMLError(f"LTPDA XML {w}: {x.size} x values for {y.size} y values")
            data.update(x=x, xunits=xunits)
        return kind, data
    w = where
    data["iunits"] = format_unit(to_astropy(D.unit_factors(D.child(elem, "iunits")))[0])
    data["ounits"] = format_unit(to_astropy(D.unit_factors(D.child(elem, "ounits")))[0])
    if elem.tag == "pzmodel":
        data["gain"] = _scalar(D.child(elem, "gain"), f"{w} gain") or 0.0
        data["delay"] = _scalar(D.child(elem, "delay"), f"{w} delay") or 0.0
        for key in ("poles", "zeros"):
            holder = D.child(elem, key)
            roots: list[Any] = []
            for pz in (holder.iter("pz") if holder is not None else ()):
                if D.shape_of(pz, f"{w} pz") in ((0, 0), (1, 0), (0, 1)):
                    continue
                f = _attr_scalar(pz.get("f"), f"{w} pz f")
                q = _attr_scalar(pz.get("q"), f"{w} pz q")
                roots.append(f if q is None else [f, q])
            data[key] = roots
        return "PZModel", data
    if elem.tag == "rational":
        data["num"] = _flat(np.real(D.numbers(D.child(elem, "num"), f"{w} num")))
        data["den"] = _flat(np.real(D.numbers(D.child(elem, "den"), f"{w} den")))
        data["delay"] = _scalar(D.child(elem, "delay"), f"{w} delay") or 0.0
        return "Rational", data
    if elem.tag == "parfrac":
        data["residues"] = _flat(D.numbers(D.child(elem, "res"), f"{w} res"))
        data["poles"] = _flat(D.numbers(D.child(elem, "poles"), f"{w} poles"))
        data["direct"] = _flat(np.real(D.numbers(D.child(elem, "dir"), f"{w} dir")))
        data["delay"] = _scalar(D.child(elem, "delay"), f"{w} delay") or 0.0
        return "ParFrac", data
    if elem.tag == "miir":
        data["num"] = _flat(np.real(D.numbers(D.child(elem, "a"), f"{w} a")))
        data["den"] = _flat(np.real(D.numbers(D.child(elem, "b"), f"{w} b")))
        fs = _scalar(D.child(elem, "fs"), f"{w} fs")
        if fs is None or not fs > 0:
            raise XMLError(f"LTPDA XML {w}: a miir needs fs > 0 (fs={fs!r})")
        data["fs"] = fs
        return "MIIR", data
    return "SSM", _read_ssm(elem, w, data)


def _attr_scalar(text: str | None, where: str) -> float | None:
    if text is None or not text.strip() or text.strip() == "[]":
        return None
    arr = D.matlab_literal(text, where)
    if arr.size == 0:
        return None
    v = float(np.real(arr.reshape(-1)[0]))
    return None if np.isnan(v) else v


def _blocks(holder: Element | None, where: str) -> list[dict[str, Any]]:
    out = []
    for b in (holder.iter("ssmblock") if holder is not None else ()):
        if D.shape_of(b, where) in ((0, 0), (1, 0), (0, 1)):
            continue
        ports = []
        ph = D.child(b, "ports")
        for p in (ph.iter("ssmport") if ph is not None else ()):
            if D.shape_of(p, where) in ((0, 0), (1, 0), (0, 1)):
                continue
            unit, _ = to_astropy(D.unit_factors(D.child(p, "units")))
            ports.append({"name": D.string_of(D.child(p, "name")), "units": format_unit(unit),
                          "description": D.string_of(D.child(p, "description"))})
        out.append({"name": D.string_of(D.child(b, "name")), "ports": ports,
                    "description": D.string_of(D.child(b, "description"))})
    return out


def _block_matrix(holder: Element | None, rows: list[int], cols: list[int], where: str) -> np.ndarray:
    """Assemble LTPDA's cell array of blocks (column-major cells) into one matrix."""
    out = np.zeros((sum(rows), sum(cols)))
    if holder is None:
        return out
    cells = [c for c in holder if c.tag == "cell"]
    shape = D.shape_of(holder, where, "cellShape") if holder.get("cellShape") else (len(rows), len(cols))
    if shape != (len(rows), len(cols)) or len(cells) not in (0, shape[0] * shape[1]):
        raise XMLError(f"LTPDA XML {where}: {len(cells)} blocks in a cell of shape {shape} for "
                       f"{len(rows)}×{len(cols)} block rows×columns")
    r0 = np.concatenate([[0], np.cumsum(rows)])
    c0 = np.concatenate([[0], np.cumsum(cols)])
    for k, cell in enumerate(cells):
        i, j = k % shape[0], k // shape[0]  # MATLAB stores cells column by column
        if cell.get("type") == "sym":
            raise XMLError(f"LTPDA XML {where}: symbolic ssm matrices cannot be imported; "
                           "substitute the parameters in LTPDA first")
        m = D.numbers(cell, where)
        if m.size == 0:
            continue
        if m.shape != (rows[i], cols[j]):
            raise XMLError(f"LTPDA XML {where}: block ({i + 1}, {j + 1}) is {m.shape[0]}×{m.shape[1]}, "
                           f"expected {rows[i]}×{cols[j]}")
        out[r0[i]:r0[i + 1], c0[j]:c0[j + 1]] = np.real(m)
    return out


def _read_ssm(elem: Element, w: str, data: dict[str, Any]) -> dict[str, Any]:
    ins, sts, outs = (_blocks(D.child(elem, k), f"{w} {k}") for k in ("inputs", "states", "outputs"))
    ni, ns, no = ([len(b["ports"]) for b in blocks] for blocks in (ins, sts, outs))
    data.update(inputs=ins, states=sts, outputs=outs,
                A=_block_matrix(D.child(elem, "amats"), ns, ns, f"{w} amats"),
                B=_block_matrix(D.child(elem, "bmats"), ns, ni, f"{w} bmats"),
                C=_block_matrix(D.child(elem, "cmats"), no, ns, f"{w} cmats"),
                D=_block_matrix(D.child(elem, "dmats"), no, ni, f"{w} dmats"),
                timestep=_scalar(D.child(elem, "timestep"), f"{w} timestep") or 0.0)
    return data


# -- LTPDA history nodes ---------------------------------------------------------------------------

def _key(raw: str) -> str:
    names = D.matlab_strings(raw)
    key = names[0] if names else raw.strip().strip("'")
    return "x" + key if key.startswith("__") else key


def _recordable(value: Any) -> Any:
    """Dict keys that a history may hold (never starting with ``__``)."""
    if isinstance(value, dict):
        return {("x" + k if k.startswith("__") else k): _recordable(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_recordable(v) for v in value]
    return value


def _history_node(h: Element, fname: str) -> dict[str, Any]:
    where = f"{fname} <history {h.get('UUID', '')[:8]}>"
    info = (h.get("methodInfo") or "").split("#")
    params: dict[str, Any] = {}
    plist = D.child(h, "plistUsed")
    for p in (D.children(plist, "param") if plist is not None else ()):
        val = D.child(p, "val")
        params[_key(p.get("key", ""))] = D.value_of(val, f"{where} {p.get('key')}") if val is not None else None
    inputs: list[str] = []
    for ih in D.children(h, "inhists"):
        inputs.extend(ih.get("UUID", "").split())
    proctime = (h.get("proctime") or "").strip()
    try:
        ms = int(proctime)
        when = Time(float(ms // 1000), (ms % 1000) / 1000.0, format="unix", scale="utc").isot
    except ValueError:
        when = ""
    creator = (h.get("creator") or "").split("#")
    return {"uuid": h.get("UUID", ""),
            "method": info[1] if len(info) > 1 else "",
            "class": info[2] if len(info) > 2 else h.get("objectClass", ""),
            "category": info[3] if len(info) > 3 else "",
            "params": _recordable(params),
            "inputs": inputs,
            "invars": D.matlab_strings(h.get("methodInvars")),
            "time": when,
            "creator": {"user": creator[1] if len(creator) > 1 else "",
                        "ltpda": creator[-2] if len(creator) > 2 else ""}}


def ltpda_steps(params: Mapping[str, Any]) -> tuple[list[dict[str, Any]], str]:
    """The LTPDA steps recorded by an ``import_ltpda`` node, for :meth:`History.steps`.

    Returns ``(steps, root uuid)``; each step has ``uuid``, ``op`` (``ltpda:method``),
    ``params``, ``inputs`` (uuids) and ``time``.
    """
    ltpda = params.get("ltpda") or {}
    steps = []
    for node in ltpda.get("history") or []:
        if not isinstance(node, Mapping):
            continue
        steps.append({"uuid": str(node.get("uuid", "")),
                      "op": f"ltpda:{node.get('class', '')}/{node.get('method', '')}",
                      "params": dict(node.get("params") or {}),
                      "inputs": [str(u) for u in node.get("inputs") or []],
                      "time": str(node.get("time", ""))})
    return steps, str(ltpda.get("root", ""))


def _import_command(args: Any) -> int:
    """``pyltpda import-ltpda FILE... -o OUT.lt``: LTPDA XML files into one native file."""
    from pyltpda.io.native import save

    objs: list[LTPDAObject] = []
    for f in args.files:
        got = read_ltpda_xml(f)
        for obj in got:
            print(f"{f}: {obj!r} ({len(obj.history.steps()) - 1} LTPDA steps)")
        objs.extend(got)
    save(objs, args.output)
    print(f"wrote {len(objs)} object(s) to {args.output}")
    return 0


def _add_command(sub: Any) -> None:
    p = sub.add_parser("import-ltpda", help="convert LTPDA XML files into a native pyltpda file")
    p.add_argument("files", nargs="+", help="LTPDA .xml files")
    p.add_argument("-o", "--output", required=True, help="the native file to write (.lt)")
    p.set_defaults(func=_import_command)


def _register() -> None:
    from pyltpda.cli.main import register_command
    from pyltpda.history.history import register_step_expander

    register_step_expander("import_ltpda", ltpda_steps)
    register_command(_add_command)


_register()
