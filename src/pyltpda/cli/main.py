"""``pyltpda`` command line: info, script, rebuild, demo, catalogue, repo (repositories), exercise."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

__all__ = ["main", "register_command"]

# Subcommand providers: name -> function(subparsers) adding the parser with set_defaults(func=...).
_EXTRA: list[Callable[[argparse._SubParsersAction], None]] = []


def register_command(add: Callable[[argparse._SubParsersAction], None]) -> None:
    """Let other subpackages (e.g. the repository) add subcommands."""
    _EXTRA.append(add)


def _info(args: argparse.Namespace) -> int:
    import pyltpda as lt
    from pyltpda.history.stored import printable

    # Stored text (names, descriptions, parameter values) is shown with control characters
    # escaped: a name cannot move the cursor, clear the screen or fake further lines.
    for obj in lt.load_all(args.file):
        print(printable(repr(obj)))
        for key, value in obj._summary().items():
            print(f"  {printable(str(key))}: {printable(str(value))}")
        steps = obj.history.steps()
        print(f"  history ({len(steps)} steps):")
        for step in steps:
            print(f"    {printable(str(step))}")
    return 0


def _script(args: argparse.Namespace) -> int:
    import pyltpda as lt

    objs = lt.load_all(args.file)
    if args.index >= len(objs):
        print(f"error: --index={args.index} but the file holds {len(objs)} objects", file=sys.stderr)
        return 2
    text = objs[args.index].history.to_script()
    if args.output:
        Path(args.output).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


def _rebuild(args: argparse.Namespace) -> int:
    import pyltpda as lt

    status = 0
    for i, obj in enumerate(lt.load_all(args.file)):
        v = lt.verify(obj, rtol=args.rtol)
        if not v.within_tolerance:
            status = 1
            print(f"object {i} ({obj.name!r}): DIFFERS")
            for d in v.differences:
                print(f"  {d}")
        else:
            print(f"object {i} ({obj.name!r}): {v}")
    return status


def _demo(args: argparse.Namespace) -> int:
    from pyltpda.demos import run_demo

    ctx = run_demo(Path(args.output), args.parts or None)
    if ctx.failures:
        print(f"demo: {len(ctx.failures)} check(s) failed", file=sys.stderr)
        return 1
    print(f"demo: all checks passed; outputs in {args.output}/")
    return 0


def _catalogue(args: argparse.Namespace) -> int:
    from pyltpda.catalogue import catalogue_markdown

    text = catalogue_markdown()
    if args.output:
        Path(args.output).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


_DESCRIPTION = """pyltpda: analysis of data from precision experiments (LISA Pathfinder, LISA,
torsion pendulums), with replayable history.

Files are pyltpda's native .lt files (obj.save(path) in Python)."""

_EPILOG = "Run 'pyltpda COMMAND --help' for the options of a command."


def _command(sub: argparse._SubParsersAction, name: str, text: str) -> argparse.ArgumentParser:
    parser: argparse.ArgumentParser = sub.add_parser(name, help=text, description=text[:1].upper() + text[1:] + ".")
    return parser


def build_parser() -> argparse.ArgumentParser:
    from pyltpda._version import __version__
    from pyltpda.demos import PARTS

    parser = argparse.ArgumentParser(prog="pyltpda", description=_DESCRIPTION, epilog=_EPILOG,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"pyltpda {__version__}",
                        help="print pyltpda's version and exit")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = _command(sub, "info", "summary and history steps of every object in a file")
    p.add_argument("file", help="a native .lt file")
    p.set_defaults(func=_info)
    p = _command(sub, "script", "print the Python script that rebuilds an object of a file")
    p.add_argument("file", help="a native .lt file")
    p.add_argument("--index", type=int, default=0, help="which object of the file (0-based; default 0)")
    p.add_argument("-o", "--output", help="write the script to this file instead of printing it")
    p.set_defaults(func=_script)
    p = _command(sub, "rebuild", "rebuild the objects of a file and report which reproducibility "
                                 "guarantee held: bit-identical, equal within tolerance, or where they differ")
    p.add_argument("file", help="a native .lt file")
    p.add_argument("--rtol", type=float, default=1e-9,
                   help="tolerance relative to each array's largest value, for results made on "
                        "another machine (default 1e-9)")
    p.set_defaults(func=_rebuild)
    p = _command(sub, "demo", "run the demonstration analysis and check its results")
    p.add_argument("--output", default="demo-output", help="folder for the demo's files and figures "
                                                            "(default demo-output)")
    p.add_argument("--parts", nargs="*", choices=PARTS, metavar="PART",
                   help=f"run only these parts, in the order given, each after the parts whose results it "
                        f"uses (default all: {' '.join(PARTS)})")
    p.set_defaults(func=_demo)
    p = _command(sub, "catalogue", "write the method catalogue (Markdown) from the registry")
    p.add_argument("-o", "--output", help="write it to this file instead of printing it")
    p.set_defaults(func=_catalogue)
    import pyltpda  # noqa: F401  (lets subpackages register their commands)

    for add in _EXTRA:
        add(sub)
    from pyltpda.exercise.cli import add_command as _exercise

    _exercise(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from pyltpda.errors import PyltpdaError

    args = build_parser().parse_args(argv)
    try:
        code = int(args.func(args) or 0)
        sys.stdout.flush()  # inside the try: a closed pipe is noticed here, not at exit
        return code
    except BrokenPipeError:
        # the reader went away (`pyltpda repo query --json | head`): stop quietly, as Unix tools do
        _silence_stdout()
        return 141  # 128 + SIGPIPE
    except (PyltpdaError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


def _silence_stdout() -> None:
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # pragma: no cover - stdout is no real file
        pass


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
