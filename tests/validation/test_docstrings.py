"""Every parameter of every registered operation is documented in its numpydoc ``Parameters`` section.

Modelled on python-control's ``tests/docstrings_test.py``: the registry gives each operation's
signature; the docstring's ``Parameters`` section must name every parameter (``*args`` as ``*name``
or ``name``) and nothing that is not a parameter.  New operations are checked the moment they are
registered: there is no list of exceptions.
"""

from __future__ import annotations

import inspect
import re

import pytest

import pyltpda as lt  # noqa: F401  (registers every operation)
from pyltpda.history.registry import registry

_HEADER = re.compile(r"^(?P<names>\*{0,2}[A-Za-z_][\w]*(\s*,\s*\*{0,2}[A-Za-z_][\w]*)*)\s*(:.*)?$")


def documented_parameters(doc: str) -> list[str]:
    """The names listed in a numpydoc ``Parameters`` (and ``Other Parameters``) section."""
    lines = inspect.cleandoc(doc).splitlines()
    names: list[str] = []
    i = 0
    while i < len(lines) - 1:
        title, rule = lines[i].strip(), lines[i + 1].strip()
        if title in ("Parameters", "Other Parameters") and rule and set(rule) == {"-"}:
            i += 2
            while i < len(lines):
                line = lines[i]
                if i + 1 < len(lines) and lines[i + 1].strip() and set(lines[i + 1].strip()) == {"-"} \
                        and not line.startswith(" "):
                    break  # the next section
                if line and not line.startswith(" "):
                    m = _HEADER.match(line.strip())
                    if m:
                        names += [n.strip().lstrip("*") for n in m.group("names").split(",")]
                i += 1
            continue
        i += 1
    return names


def _ops():
    return sorted(registry().items())


def test_the_parser_reads_numpydoc():
    doc = """Summary.

    Parameters
    ----------
    x : int
        The x.
    a, b : float
        Two.
    *args
        More.

    Returns
    -------
    y : float
    """
    assert documented_parameters(doc) == ["x", "a", "b", "args"]


@pytest.mark.parametrize(("name", "op"), _ops(), ids=[n for n, _ in _ops()])
def test_every_parameter_is_documented(name, op):
    declared = list(op.signature.parameters)
    documented = documented_parameters(op.doc)
    missing = [p for p in declared if p not in documented]
    extra = [p for p in documented if p not in declared]
    assert not missing, f"{name}: parameters not documented under 'Parameters': {missing}"
    assert not extra, f"{name}: documented parameters that are not in the signature: {extra}"



def test_shared_parameter_docs_are_filled_and_selected():
    from pyltpda._docs import fill_doc, parameter_entries

    def source(a, b):
        """S.

        Parameters
        ----------
        a : int
            The a.
        b, c : float
            B and c.
        """

    block = parameter_entries(source, ["b"])
    assert block == "b, c : float\n    B and c."

    @fill_doc(shared=block)
    def target(b):
        """T.

        Parameters
        ----------
        %(shared)s
        """

    assert documented_parameters(target.__doc__) == ["b", "c"]
    assert "        B and c." in target.__doc__  # indented as the marker line
    with pytest.raises(KeyError):
        parameter_entries(source, ["nosuch"])
