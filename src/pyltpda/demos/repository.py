"""Demo part: submit the demo's results to the embedded repository, query, retrieve, rebuild."""

from __future__ import annotations

import os
from typing import Any

import pyltpda as lt
from pyltpda.demos import DemoContext
from pyltpda.errors import SchemaVersionError
from pyltpda.objects.base import LTPDAObject
from pyltpda.repository import Repository


def _objects(value: Any, out: list[LTPDAObject]) -> None:
    if isinstance(value, LTPDAObject):
        if all(value is not o for o in out):
            out.append(value)
    elif isinstance(value, dict):
        for v in value.values():
            _objects(v, out)
    elif isinstance(value, list | tuple):
        for v in value:
            _objects(v, out)


def run(ctx: DemoContext) -> None:
    url = os.environ.get("PYLTPDA_REPOSITORY") or f"sqlite:///{(ctx.output / 'repository.db').resolve()}"
    try:
        repo = Repository(url)
    except SchemaVersionError:
        raise
    except lt.errors.RepositoryError:
        repo = Repository.init(url)
    objs: list[LTPDAObject] = []
    _objects(list(ctx.objects.values()), objs)
    ctx.say(f"  repository {repo.url}: {repo.count()} objects before this run")
    if not objs:
        ctx.check(False, "the demo produced pyltpda objects to submit")
        return
    with repo:
        res = repo.submit(objs, experiment_title="pyltpda demonstration",
                          experiment_description="synthetic LISA Pathfinder-like displacement data",
                          analysis_description="results of the pyltpda demo parts run before this one",
                          keywords=["demo", "pyltpda"], quantity="displacement")
        ctx.say(f"  submitted {len(res.ids)} object(s) as collection {res.collection_id}")
        found = repo.query(keywords="demo", submitted_after=repo.collection(res.collection_id).submitted)
        ctx.check({r.uuid for r in found} >= set(res.uuids),
                  f"query(keywords='demo') finds the {len(res.ids)} submitted object(s)")
        for rec in found[-5:]:
            ctx.say(f"    {rec}")
        target = ctx.objects.get("data")
        target = target if isinstance(target, LTPDAObject) else objs[-1]
        got = repo.retrieve(target.uuid)
        ctx.check(got.equals(target) and got.uuid == target.uuid,
                  f"retrieved {target.name!r} by uuid equals the submitted object")
        rebuilt = lt.rebuild(got)
        ctx.check(rebuilt.equals(got), f"rebuild of the retrieved {target.name!r} equals it")
        lin = repo.lineage(target.uuid)
        ctx.say(f"  lineage of {target.name!r}: {lin.steps} history steps, "
                f"{len(lin.ancestors)} stored ancestor(s), {len(lin.descendants)} descendant(s)")
        report = repo.fsck()
        ctx.check(report.clean, f"fsck: {str(report).splitlines()[-1]}")
