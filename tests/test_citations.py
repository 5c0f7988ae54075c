"""Code and docs cite only what a reader of the repository can open.

The team's working notes (the shared LPF and formula notes, the API and design briefs) live outside
the repository; docs/references.md restates what pyltpda relies on from them with the original
papers and LTPDA sources, and that is what code and docs cite.  Tests may still *read* shared
reference data (windows table, LTPDA XML files); they are not scanned here.
"""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = re.compile(r"\b(?:LPF|REFERENCES|API|DESIGN)\.md\b|\.\./shared")


def _scanned() -> list[Path]:
    files = [*sorted((ROOT / "src").rglob("*.py")), *sorted((ROOT / "src").rglob("*.pyi")),
             *sorted((ROOT / "docs").rglob("*.md")), ROOT / "README.md", ROOT / "mkdocs.yml"]
    return [f for f in files if f.is_file()]


def test_no_citation_of_files_outside_the_repository() -> None:
    offences = [f"{path.relative_to(ROOT)}:{lineno}: {line.strip()[:100]}"
                for path in _scanned()
                for lineno, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
                if FORBIDDEN.search(line)]
    assert not offences, ("cite docs/references.md (add a section there) instead of notes outside "
                          "the repository:\n" + "\n".join(offences))


def test_the_pattern_catches_what_it_must() -> None:
    # The scan is only as good as its pattern: each spelling used before the sweep is caught.
    for text in ("see LPF.md §1.1", "(REFERENCES.md)", "../shared/reference/windows.csv", "API.md"):
        assert FORBIDDEN.search(text), text
    for text in ("docs/references.md, *Spectral windows*", "docs/api/index.md", "shared memory"):
        assert not FORBIDDEN.search(text), text
