"""The method catalogue, generated from the operation registry."""

from __future__ import annotations

import inspect

from pyltpda.history.registry import registry

__all__ = ["catalogue_markdown"]


def catalogue_markdown() -> str:
    """Markdown listing every registered operation by category, with signature and summary."""
    ops = registry()
    cats: dict[str, list] = {}
    for op in ops.values():
        cats.setdefault(op.category, []).append(op)
    lines = ["# Method catalogue", "",
             "Generated from the operation registry (`pyltpda catalogue`); every entry is a recorded",
             f"operation. {len(ops)} operations in {len(cats)} categories.", ""]
    for cat in sorted(cats):
        lines += [f"## {cat}", "", "| operation | call | summary |", "|---|---|---|"]
        for op in sorted(cats[cat], key=lambda o: o.name):
            params = []
            for name, p in op.signature.parameters.items():
                if p.default is inspect.Parameter.empty:
                    params.append(name)
                else:
                    params.append(f"{name}={p.default!r}")
            call = op.script.split(":", 1)[-1] if op.script != "method" else \
                f"{'/'.join(op.methods)}.{op.method_name}"
            sig = ", ".join(params).replace("|", "\\|")
            summary = op.summary.replace("|", "\\|")
            lines.append(f"| `{op.name}` | `{call}({sig})` | {summary} |")
        lines.append("")
    return "\n".join(lines)
