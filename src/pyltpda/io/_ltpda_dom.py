"""A hardened reader for LTPDA's XML format: elements to plain Python values (no objects built).

LTPDA (``utils.xml`` and the ``attachToDom``/``fromDom`` methods of its classes)
writes ``<ltpda_object ltpda_version="…">`` holding a ``<historyRoot>`` of
``<history>`` nodes and the objects themselves.  Numbers are text: a scalar
``<x shape="1x1" type="double">1.5</x>``; a real vector of up to 50000 values
as one whitespace-separated text; longer vectors (``type="doubleVector"``) and
matrices (``type="doubleMatrix"``) as ``<realData>``/``<imagData>`` children of
row texts; small matrices and complex values as MATLAB literals
(``[1 2;3 4]``, ``[1+2i 3-4i]``).  Strings encode newlines as ``(NL)``.

Nothing is evaluated: MATLAB literals are parsed by a regular grammar of
numbers, and LTPDA's stored expressions stay strings.  The parser refuses
DTDs and entities (``defusedxml``: billion laughs, external entities), nesting
deeper than :data:`MAX_DEPTH`, and any count of numbers that differs from the
declared ``shape``; a declared shape is only compared with the numbers found,
never used to allocate.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Iterator
from typing import Any
from xml.etree.ElementTree import Element

import numpy as np

from pyltpda.errors import InvalidObjectError

__all__ = ["MAX_DEPTH", "XMLError", "children", "child", "matlab_strings", "numbers", "parse",
           "shape_of", "string_of", "value_of"]

#: Deepest element nesting accepted (LTPDA's own files nest about 12 deep).
MAX_DEPTH = 64
#: Most elements accepted in one file (the 10⁷-sample series of the benchmark has ~300).
MAX_ELEMENTS = 2_000_000
#: Largest number of values in one declared shape.
MAX_VALUES = 1 << 31

_NUMERIC_TYPES = {"double", "single", "float", "logical", "doubleVector", "doubleMatrix"}
_NEWLINE = "(NL)"


class XMLError(InvalidObjectError):
    """An LTPDA XML file that is malformed, hostile, or of a layout this reader does not know."""


def _fail(where: str, reason: str) -> XMLError:
    return XMLError(f"LTPDA XML {where}: {reason}")


def parse(source: Any, name: str = "file") -> Element:
    """Parse ``source`` (path or binary file) into an element tree, hardened.

    Numeric texts are converted while parsing (so the file's text is not held
    twice) and stored on the element as ``elem.attrib["__values__"]`` is not
    used: the converted array replaces ``elem.text`` by an ndarray.
    """
    try:
        from defusedxml import DefusedXmlException
        from defusedxml.ElementTree import iterparse
    except ImportError as exc:  # pragma: no cover - a declared dependency
        raise ImportError("reading LTPDA XML needs the 'defusedxml' package") from exc
    from xml.etree.ElementTree import ParseError

    depth = 0
    count = 0
    root: Element | None = None
    try:
        for event, elem in iterparse(source, events=("start", "end"), forbid_dtd=True,
                                     forbid_entities=True, forbid_external=True):
            if event == "start":
                depth += 1
                count += 1
                if depth > MAX_DEPTH:
                    raise _fail(name, f"elements nested deeper than {MAX_DEPTH} levels "
                                      f"(at <{elem.tag}>): refused")
                if count > MAX_ELEMENTS:
                    raise _fail(name, f"more than {MAX_ELEMENTS} elements: refused")
                if root is None:
                    root = elem
            else:
                depth -= 1
                _convert_numeric_text(elem, name)
    except DefusedXmlException as exc:
        raise _fail(name, f"refused ({type(exc).__name__}: DTDs, entities and external "
                          "references are not allowed)") from None
    except ParseError as exc:
        raise _fail(name, f"not well-formed XML ({exc})") from None
    if root is None or root.tag != "ltpda_object":
        raise _fail(name, f"the root element is <{getattr(root, 'tag', '?')}>, not <ltpda_object>")
    return root


def _convert_numeric_text(elem: Element, name: str) -> None:
    """Numbers of a numeric leaf (a ``doubleVector``/``doubleMatrix`` row or a plain vector)."""
    text = elem.text
    if text is None or len(elem):
        return
    kind = elem.get("type")
    if elem.tag in ("doubleVector", "doubleMatrix", "matrix", "vector") or (
            kind in _NUMERIC_TYPES and "[" not in text and len(text) > 64):
        elem.text = _plain_numbers(text, f"{name} <{elem.tag}>")  # type: ignore[assignment]


_FLOAT = r"[-+]?(?:\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?|Inf|inf|NaN|nan)"


def _plain_numbers(text: str, where: str) -> np.ndarray:
    """Whitespace-separated real numbers (MATLAB ``%.17g``, ``NaN``, ``Inf``)."""
    with warnings.catch_warnings():
        # numpy signals a token it cannot read with a DeprecationWarning (an error here)
        warnings.simplefilter("error", DeprecationWarning)
        try:
            arr = np.fromstring(text, dtype=np.float64, sep=" ")  # parses; never evaluates
        except (DeprecationWarning, ValueError):
            arr = None
    tokens = text.split()
    if arr is None or arr.size != len(tokens):
        for i, tok in enumerate(tokens):
            try:
                float(tok)
            except ValueError:
                raise _fail(where, f"value {i + 1} ({tok[:40]!r}) is not a number") from None
        raise _fail(where, f"{len(tokens)} values could not be read as numbers")
    return arr


def _complex_token(tok: str, where: str) -> complex:
    t = tok.strip().replace(" ", "")
    m = re.fullmatch(rf"({_FLOAT})?(?:([-+])({_FLOAT})?([ij]))?", t)
    if m and (m.group(1) or m.group(4)):
        re_part = float(m.group(1)) if m.group(1) else 0.0
        if m.group(4):
            im = float(m.group(3)) if m.group(3) else 1.0
            return complex(re_part, -im if m.group(2) == "-" else im)
        return complex(re_part, 0.0)
    m = re.fullmatch(rf"([-+]?)({_FLOAT})?([ij])", t)
    if m:
        im = float(m.group(2)) if m.group(2) else 1.0
        return complex(0.0, -im if m.group(1) == "-" else im)
    raise _fail(where, f"{tok[:40]!r} is not a number")


def matlab_literal(text: str, where: str) -> np.ndarray:
    """A MATLAB numeric literal ``[1 2;3 4]``, ``[1+2i 3]``, ``int8([0 1])``, ``true`` (no eval)."""
    t = text.strip()
    m = re.fullmatch(r"(?:u?int(?:8|16|32|64)|double|single|logical)\((.*)\)", t, flags=re.S)
    if m:
        t = m.group(1).strip()
    if t in ("true", "false"):
        return np.array([[t == "true"]], dtype=np.float64)
    if t.startswith("["):
        if not t.endswith("]"):
            raise _fail(where, f"unbalanced brackets in {text[:40]!r}")
        t = t[1:-1]
    if "[" in t or "]" in t:
        raise _fail(where, f"nested brackets in {text[:40]!r}")
    out: list[list[complex]] = []
    for row in t.replace("\n", ";").split(";"):
        items = [x for x in re.split(r"[\s,]+", row.strip()) if x]
        out.append([_complex_token(x, where) for x in items])
    if out and all(len(r) == 0 for r in out):
        return np.zeros((0, 0))
    width = len(out[0])
    if any(len(r) != width for r in out):
        raise _fail(where, f"rows of different lengths in {text[:40]!r}")
    arr = np.array(out, dtype=np.complex128)
    if not np.any(arr.imag):
        return arr.real.copy()
    return arr


def shape_of(elem: Element, where: str, attr: str = "shape") -> tuple[int, int]:
    """The ``RxC`` shape attribute (default 1x1)."""
    text = elem.get(attr)
    if text is None:
        return (1, 1)
    m = re.fullmatch(r"\s*(\d{1,12})x(\d{1,12})\s*", text)
    if not m:
        raise _fail(where, f"{attr}={text!r} is not a 'RxC' shape")
    r, c = int(m.group(1)), int(m.group(2))
    if r * c > MAX_VALUES:
        raise _fail(where, f"declared {attr}={text!r} ({r * c} values) is larger than any "
                           "LTPDA object: refused")
    return r, c


def children(elem: Element, tag: str | None = None) -> Iterator[Element]:
    return (c for c in elem if tag is None or c.tag == tag)


def child(elem: Element, tag: str) -> Element | None:
    for c in elem:
        if c.tag == tag:
            return c
    return None


def string_of(elem: Element | None) -> str:
    """A ``char`` element's text, LTPDA's ``(NL)`` turned back into newlines."""
    if elem is None or elem.text is None or isinstance(elem.text, np.ndarray):
        return ""
    return str(elem.text).replace(_NEWLINE, "\n")


def _rows_values(node: Element, where: str) -> np.ndarray:
    parts = []
    for row in node:
        if isinstance(row.text, np.ndarray):
            parts.append(row.text)
        elif row.text is not None and row.text.strip():
            parts.append(_plain_numbers(row.text, where))
    if not parts:
        return np.zeros(0)
    return parts[0] if len(parts) == 1 else np.concatenate(parts)


def numbers(elem: Element | None, where: str) -> np.ndarray:
    """The array of a numeric element, in its declared shape (2-D, MATLAB column order).

    Handles the scalar/short vector text, MATLAB literals and the
    ``realData``/``imagData`` layouts; the count must equal the shape.
    """
    if elem is None:
        return np.zeros((0, 0))
    shape = shape_of(elem, where)
    expected = shape[0] * shape[1]
    kind = elem.get("type", "double")
    real = child(elem, "realData")
    if real is not None:
        values: np.ndarray = _rows_values(real, where)
        imag = child(elem, "imagData")
        if imag is not None:
            iv = _rows_values(imag, where)
            if iv.size != values.size:
                raise _fail(where, f"{values.size} real but {iv.size} imaginary values")
            values = values + 1j * iv
        if kind == "doubleMatrix" or real.get("type") == "doubleMatrix":
            rows = list(real)
            if values.size != expected:
                raise _fail(where, f"shape={elem.get('shape')!r} declares {expected} values, "
                                   f"the data hold {values.size}")
            # rows of a matrix are stored one per element: row-major
            return values.reshape(len(rows), -1) if rows and values.size % len(rows) == 0 \
                else values.reshape(shape)
    elif isinstance(elem.text, np.ndarray):
        values = elem.text
    else:
        text = (elem.text or "").strip()
        if expected == 0:
            if text:
                raise _fail(where, f"shape={elem.get('shape')!r} is empty but the element holds data")
            return np.zeros(shape)
        if "[" in text or re.search(r"\d[ij]\b|\b[ij]\b|\(", text):
            lit = matlab_literal(text, where)
            if lit.size != expected:
                raise _fail(where, f"shape={elem.get('shape')!r} declares {expected} values, "
                                   f"the data hold {lit.size}")
            return lit.reshape(shape) if lit.shape != shape else lit
        values = _plain_numbers(text, where)
    if values.size != expected:
        raise _fail(where, f"shape={elem.get('shape')!r} declares {expected} values, the data hold "
                           f"{values.size}")
    return values.reshape(shape, order="F")


def matlab_strings(text: str | None) -> list[str]:
    """The strings of a MATLAB cell literal ``{'a', 'b'}`` (or ``cell(0,0)``); no eval."""
    if not text:
        return []
    return [s.replace("''", "'") for s in re.findall(r"'((?:[^']|'')*)'", text)]


def _scalar_or_list(arr: np.ndarray, kind: str) -> Any:
    if kind == "logical":
        arr = arr.astype(bool)
    if arr.size == 1:
        v = arr.reshape(-1)[0]
        if isinstance(v, np.bool_):
            return bool(v)
        if np.iscomplexobj(arr):
            return complex(v)
        f = float(v)
        return int(f) if kind.startswith(("int", "uint")) and math.isfinite(f) else f
    if arr.size <= 64:
        flat = arr.reshape(arr.shape[0], -1) if arr.ndim == 2 and min(arr.shape) > 1 else arr.reshape(-1)
        return flat.tolist()
    return np.ascontiguousarray(arr)


def value_of(elem: Element, where: str, depth: int = 0) -> Any:
    """An LTPDA parameter or field value as inert Python data (numbers, strings, lists, dicts)."""
    if depth > MAX_DEPTH:  # pragma: no cover - the parser already limits nesting
        raise _fail(where, "values nested too deeply")
    kind = elem.get("type", "")
    if kind in _NUMERIC_TYPES or kind.startswith(("int", "uint")):
        return _scalar_or_list(numbers(elem, where), kind)
    if kind in ("char", "") and not len(elem):
        return string_of(elem)
    if kind == "cellstr":
        return matlab_strings(elem.text if isinstance(elem.text, str) else "")
    if kind == "cell":
        return [value_of(c, where, depth + 1) for c in elem]
    if kind == "struct":
        items = [{f.tag: value_of(f, f"{where}.{f.tag}", depth + 1) for f in s} for s in elem]
        return items[0] if len(items) == 1 else items
    if kind == "history":
        return {"ltpda_history": elem.get("val", "").split()}
    if kind == "unit":
        return unit_string(elem)
    if kind == "time":
        t = child(elem, "time")
        return {"utc_epoch_milli": (t.get("utc_epoch_milli", "").strip() if t is not None else "")}
    if kind == "empty-cell":
        return []
    # an LTPDA object (specwin, plist, pz, ao, ...): its fields, by element name
    if len(elem) == 1 and elem[0].tag == kind:
        return {"class": kind, **_fields(elem[0], where, depth)}
    return {"class": kind or elem.tag, **_fields(elem, where, depth)}


def _fields(elem: Element, where: str, depth: int) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in elem.attrib.items():
        if k not in ("shape", "type"):
            out[k] = v
    for c in elem:
        key = c.tag if c.tag not in out else f"{c.tag}_{len(out)}"
        if c.get("type") is None and len(c):
            out[key] = _fields(c, f"{where}.{c.tag}", depth + 1)
        else:
            out[key] = value_of(c, f"{where}.{c.tag}", depth + 1)
    return out


def unit_factors(elem: Element | None) -> list[tuple[str, float, int]]:
    """``(symbol, exponent, prefix power of ten)`` of every factor under a ``<units>`` element."""
    if elem is None:
        return []
    nodes = [elem] if elem.tag == "unit" else list(elem.iter("unit"))
    out: list[tuple[str, float, int]] = []
    for u in nodes:
        if shape_of(u, "unit") in ((0, 0), (1, 0), (0, 1)):
            continue
        strs = matlab_strings(u.get("strs"))
        exps = _attr_numbers(u.get("exps"), "unit exps")
        raw_vals = (u.get("vals") or "").strip()
        vals = _attr_numbers(raw_vals, "unit vals")
        if not raw_vals.startswith("int8"):  # old files store the prefix factor (1000 for k)
            vals = [round(math.log10(v)) if v > 0 else 0 for v in vals]
        if not (len(strs) == len(exps) == len(vals)):
            raise _fail("unit", f"strs={u.get('strs')!r}, exps={u.get('exps')!r} and "
                                f"vals={u.get('vals')!r} have different lengths")
        out.extend((s, float(e), int(v)) for s, e, v in zip(strs, exps, vals, strict=True))
    return out


def _attr_numbers(text: str | None, where: str) -> list[float]:
    if not text:
        return []
    arr = matlab_literal(text, where)
    if np.iscomplexobj(arr):
        raise _fail(where, f"{text!r} must be real")
    return [float(v) for v in arr.reshape(-1)]


def unit_string(elem: Element | None) -> str:
    """LTPDA's spelling of a unit element, e.g. ``"pm^2 Hz^-1"`` (for display)."""
    from pyltpda.io._ltpda_units import PREFIXES

    parts = []
    for s, e, v in unit_factors(elem):
        sym = PREFIXES.get(v, f"1e{v} ") + s
        parts.append(sym if e == 1 else f"{sym}^{e:g}")
    return " ".join(parts)
