"""Make the images of a manual page (``make docs``): run its ```python blocks in order and,
after each block that is followed by an image link ``![...](images/....png)``, save the
figure the block left in ``fig`` to that path (relative to the page).

Usage: python scripts/docs_images.py docs/plotting.md [more pages...]
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

_PIECE = re.compile(r"^```python\n(?P<code>.*?)^```\n(?P<after>(?:\s*\n)*!\[[^\]]*\]\((?P<image>[^)]+\.png)\))?",
                    re.S | re.M)


def make_images(page: Path) -> list[Path]:
    namespace: dict = {"__name__": "__docs__"}
    written = []
    for i, m in enumerate(_PIECE.finditer(page.read_text())):
        exec(compile(m.group("code"), f"{page.name}[block {i}]", "exec"), namespace)  # our own docs
        if m.group("image"):
            fig = namespace.get("fig")
            if fig is None:
                raise SystemExit(f"{page}: block {i} is followed by an image but leaves no `fig`")
            target = page.parent / m.group("image")
            target.parent.mkdir(parents=True, exist_ok=True)
            fig.savefig(target, dpi=90)
            written.append(target)
            namespace.pop("fig")
    return written


def main(argv: list[str]) -> int:
    for name in argv or ["docs/plotting.md"]:
        for path in make_images(Path(name)):
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
