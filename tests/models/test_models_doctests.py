"""Run the docstring examples of the models and filters packages."""

import doctest
import importlib

import pytest

MODULES = ["pyltpda.fitting.vectfit", "pyltpda.models._tf", "pyltpda.models.pzmodel", "pyltpda.models.rational", "pyltpda.models.ops",
           "pyltpda.filters.miir", "pyltpda.filters.mfir", "pyltpda.filters.bank", "pyltpda.filters.apply",
           "pyltpda.filters.response"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
