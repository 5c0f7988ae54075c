"""The python code blocks of docs/ssm.md run, in order, without error."""

import re
from pathlib import Path

DOC = Path(__file__).resolve().parents[2] / "docs" / "ssm.md"


def test_docs_ssm_code_blocks_run(capsys):
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)
    assert len(blocks) >= 8
    ns: dict = {}
    for i, code in enumerate(blocks):
        exec(compile(code, f"{DOC.name}[block {i}]", "exec"), ns)
    out = capsys.readouterr().out
    assert "COMMAND ('Force',)" in out
    assert "('DIST.f',) ('SENS.x', 'ACT.f')" in out
