"""``pyltpda repo``: init, upgrade, submit, get, query, lineage, fsck, grant."""

from __future__ import annotations

import argparse
import sys
from typing import Any

__all__ = ["add_command"]


def _url(args: argparse.Namespace) -> str | None:
    url, repo = getattr(args, "url", None), getattr(args, "repo", None)
    if url is not None and repo is not None and url != repo:
        raise SystemExit(f"pyltpda repo: two repositories given ({url!r} and --repo {repo!r})")
    return url if url is not None else repo


def _init(args: argparse.Namespace) -> int:
    from pyltpda.repository.engine import init_repository, resolve_url

    rev = init_repository(args.url, adopt=args.adopt)
    print(f"repository {resolve_url(args.url).render_as_string(hide_password=True)}: schema {rev}")
    return 0


def _upgrade(args: argparse.Namespace) -> int:
    from pyltpda.repository.engine import resolve_url, upgrade_repository

    rev = upgrade_repository(args.url)
    print(f"repository {resolve_url(args.url).render_as_string(hide_password=True)}: schema {rev}")
    return 0


def _open(args: argparse.Namespace, *, create: bool = False) -> Any:
    from pyltpda.repository.store import Repository

    url = _url(args)
    return Repository(url) if create else Repository._open_existing(url)


def _submit(args: argparse.Namespace) -> int:
    import pyltpda as lt

    objs = [o for f in args.files for o in lt.load_all(f)]
    with _open(args, create=True) as repo:
        res = repo.submit(objs, experiment_title=args.title, experiment_description=args.experiment,
                          analysis_description=args.analysis, quantity=args.quantity,
                          keywords=args.keyword or (), reference_ids=args.reference or (),
                          additional_authors=args.authors, additional_comments=args.comments)
    print(f"collection {res.collection_id}")
    for oid, uid, new in zip(res.ids, res.uuids, res.new, strict=True):
        print(f"{oid}\t{uid}\t{'stored' if new else 'already present'}")
    return 0


def _get(args: argparse.Namespace) -> int:
    import pyltpda as lt

    with _open(args) as repo:
        if args.collection:
            objs = repo.retrieve(collection=int(args.key))
        else:
            key: int | str = int(args.key) if args.key.isdigit() else args.key
            objs = [repo.retrieve(key)]
    lt.save(objs, args.output)
    print(f"wrote {len(objs)} object(s) to {args.output}")
    return 0


def _query(args: argparse.Namespace) -> int:
    overlaps = tuple(args.overlaps) if args.overlaps else None
    with _open(args) as repo:
        recs = repo.query(type=args.type, name=args.name, keywords=args.keyword, text=args.text,
                          submitted_after=args.after, submitted_before=args.before, overlaps=overlaps,
                          submitter=args.submitter, limit=args.limit)
    if args.json:
        import dataclasses
        import json

        print(json.dumps([{k: (v.isoformat() if hasattr(v, "isoformat") else v)
                           for k, v in dataclasses.asdict(r).items()} for r in recs], indent=1))
    else:
        for rec in recs:
            print(rec)
    print(f"{len(recs)} object(s)", file=sys.stderr)
    return 0


def _lineage(args: argparse.Namespace) -> int:
    key: int | str = int(args.key) if args.key.isdigit() else args.key
    with _open(args) as repo:
        lin = repo.lineage(key)
    print(f"{lin.uuid}: {lin.steps} history step(s)")
    print(f"ancestors ({len(lin.ancestors)}):")
    for rec in lin.ancestors:
        print(f"  {rec}")
    print(f"descendants ({len(lin.descendants)}):")
    for rec in lin.descendants:
        print(f"  {rec}")
    for what, recs in (("supersedes", lin.supersedes), ("superseded by", lin.superseded_by)):
        if recs:
            print(f"{what} ({len(recs)}):")
            for rec in recs:
                print(f"  {rec}")
    return 0


def _fsck(args: argparse.Namespace) -> int:
    from pyltpda.repository.store import Repository

    with Repository._open_existing(_url(args), damaged=True) as repo:
        rep = repo.fsck(progress=True)
    print(rep)
    return 0 if rep.clean else 1


def _grant(args: argparse.Namespace) -> int:
    from pyltpda.repository.engine import grant_role

    grant_role(args.repo, args.user, args.role)
    print(f"granted pyltpda_{args.role.removeprefix('pyltpda_')} to {args.user}")
    return 0


def add_command(sub: argparse._SubParsersAction) -> None:
    """Add the ``repo`` subcommand to the ``pyltpda`` command line."""
    p = sub.add_parser("repo", help="shared repositories: init, upgrade, submit, get, query, lineage, "
                       "fsck, grant")
    p.set_defaults(func=lambda _a: (p.print_help(), 2)[1])
    rsub = p.add_subparsers(dest="repo_command", required=True)
    url_help = "database URL or SQLite file (default: $PYLTPDA_REPOSITORY or the embedded file)"

    def with_repo(q: argparse.ArgumentParser, *, positional: bool = False) -> None:
        if positional:  # commands without other positional arguments take the URL either way
            q.add_argument("url", nargs="?", default=None, help=url_help)
        q.add_argument("--repo", "-r", default=None, help=url_help)

    q = rsub.add_parser("init", help="create a repository (and the PostgreSQL roles)")
    q.add_argument("url", nargs="?", default=None, help=url_help)
    q.add_argument("--adopt", action="store_true",
                   help="add pyltpda's tables to a database that already holds other tables")
    q.set_defaults(func=_init)
    q = rsub.add_parser("upgrade", help="migrate a repository to this pyltpda's schema")
    q.add_argument("url", nargs="?", default=None, help=url_help)
    q.set_defaults(func=_upgrade)
    q = rsub.add_parser("submit", help="submit the objects of native files, in one collection")
    q.add_argument("files", nargs="+")
    with_repo(q)
    q.add_argument("--title", required=True, help="experiment title (>= 5 characters)")
    q.add_argument("--experiment", required=True, help="experiment description (>= 10 characters)")
    q.add_argument("--analysis", required=True, help="analysis description (>= 10 characters)")
    q.add_argument("--quantity")
    q.add_argument("--keyword", "-k", action="append")
    q.add_argument("--reference", action="append")
    q.add_argument("--authors")
    q.add_argument("--comments")
    q.set_defaults(func=_submit)
    q = rsub.add_parser("get", help="retrieve an object (by uuid or id) into a native file")
    q.add_argument("key", help="uuid or integer id (a collection id with --collection)")
    q.add_argument("-o", "--output", required=True)
    q.add_argument("--collection", action="store_true")
    with_repo(q)
    q.set_defaults(func=_get)
    q = rsub.add_parser("query", help="list stored objects matching all criteria")
    with_repo(q, positional=True)
    q.add_argument("--type")
    q.add_argument("--name")
    q.add_argument("--keyword", "-k", action="append")
    q.add_argument("--text")
    q.add_argument("--after", help="submitted at or after (ISO, UTC)")
    q.add_argument("--before", help="submitted before (ISO, UTC)")
    q.add_argument("--overlaps", nargs=2, metavar=("T_START", "T_END"))
    q.add_argument("--submitter")
    q.add_argument("--limit", type=int, default=1000)
    q.add_argument("--json", action="store_true", help="print the records as JSON")
    q.set_defaults(func=_query)
    q = rsub.add_parser("lineage", help="stored ancestors and descendants of an object")
    q.add_argument("key")
    with_repo(q)
    q.set_defaults(func=_lineage)
    q = rsub.add_parser("fsck", help="re-hash every payload; report corrupt, orphaned, missing rows")
    with_repo(q, positional=True)
    q.set_defaults(func=_fsck)
    q = rsub.add_parser("grant", help="grant a role (reader, writer, admin) to a PostgreSQL user")
    q.add_argument("user")
    q.add_argument("role", choices=["reader", "writer", "admin"])
    with_repo(q)
    q.set_defaults(func=_grant)
