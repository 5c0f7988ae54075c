"""The parts of ``pyltpda demo``, run in order.

Each part is a module of this package with a ``run(ctx)`` function that
adds its analysis to the shared :class:`DemoContext`.  The operational exercise runs first: it is
the main job; the other parts tour the areas it is built from.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["PARTS", "REQUIRES", "DemoContext", "plan", "run_demo"]

#: Part modules in the order they run.
PARTS = [
    "exercise",
    "core",
    "preprocessing",
    "spectral",
    "filters",
    "ssm",
    "noise",
    "lpf",
    "fitting",
    "repository",
]


#: Parts whose analysis starts from another part's results: asked for alone, they run it first.
REQUIRES: dict[str, tuple[str, ...]] = {
    "preprocessing": ("core",),
    "spectral": ("core",),
    "filters": ("core",),
}


def plan(parts: list[str] | None = None) -> list[str]:
    """The parts to run, in order: those asked for (all by default), each after the ones it needs."""
    order: list[str] = []
    for part in parts or PARTS:
        for need in REQUIRES.get(part, ()):
            if need not in order:
                order.append(need)
        if part not in order:
            order.append(part)
    return order


@dataclass
class DemoContext:
    """What the demo parts share: the output folder, named results, a report."""

    output: Path
    objects: dict[str, Any] = field(default_factory=dict)
    lines: list[str] = field(default_factory=list)
    failures: list[str] = field(default_factory=list)

    def say(self, text: str = "") -> None:
        print(text, flush=True)
        self.lines.append(text)

    def check(self, ok: bool, what: str) -> None:
        self.say(f"  [{'ok' if ok else 'FAILED'}] {what}")
        if not ok:
            self.failures.append(what)


def run_demo(output: Path, parts: list[str] | None = None) -> DemoContext:
    unknown = [p for p in parts or () if p not in PARTS]
    if unknown:
        from pyltpda._suggest import did_you_mean
        from pyltpda.errors import ParameterError

        raise ParameterError(f"demo part {unknown[0]!r} does not exist{did_you_mean(unknown[0], PARTS)} "
                             f"(parts: {', '.join(PARTS)})")
    output.mkdir(parents=True, exist_ok=True)
    ctx = DemoContext(output=output)
    asked = set(parts or PARTS)
    for part in plan(parts):
        module = importlib.import_module(f"pyltpda.demos.{part}")
        users = [p for p in asked if part in REQUIRES.get(p, ())]
        ctx.say(f"== {part} ==" if part in asked else
                f"== {part} == (needed by {', '.join(sorted(users))})")
        module.run(ctx)
    return ctx
