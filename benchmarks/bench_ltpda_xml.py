"""LTPDA XML import speed: a 10⁷-sample time series (LTPDA's layout: ``doubleVector`` rows of
50000 ``%.17g`` numbers) read by :func:`pyltpda.io.read_ltpda_xml`, against ``numpy.fromstring``
of the same numbers (the text only, no XML, no object), goal within 3×."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _util import interleaved, report

import pyltpda as lt

N = 10_000_000
ROW = 50_000


def write(path: Path, y: np.ndarray) -> str:
    rows = []
    texts = []
    for i in range(0, y.size, ROW):
        t = " ".join(f"{v:.17g}" for v in y[i:i + ROW].tolist())
        texts.append(t)
        rows.append(f'<doubleVector type="double">{t}</doubleVector>')
    shape = f"{y.size}x1"
    path.write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n<ltpda_object ltpda_version="4.0.0"><historyRoot/>'
        '<ao UUID="bench" shape="1x1"><name shape="1x5">bench</name><data><tsdata shape="1x1">'
        f'<yaxis name="y"><data shape="{shape}" type="doubleVector"><realData shape="{shape}" '
        f'type="doubleVector">{"".join(rows)}</realData></data><ddata shape="0x0" type="double"/>'
        '<units><unit exps="[1]" shape="1x1" strs="{\'m\'}" vals="int8([0])"/></units></yaxis>'
        '<xaxis name="x"><data shape="0x0" type="double"/><ddata shape="0x0" type="double"/></xaxis>'
        '<t0><time shape="1x1" utc_epoch_milli="0"/></t0><toffset shape="1x1" type="double">0</toffset>'
        f'<fs shape="1x1" type="double">10</fs></tsdata></data></ao></ltpda_object>')
    return " ".join(texts)


def main() -> None:
    y = np.random.default_rng(1).normal(size=N)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "big.xml"
        text = write(path, y)

        def ours() -> None:
            ts = lt.io.read_ltpda_xml(path)[0]
            assert ts.y.size == N

        def baseline() -> None:
            raw = path.read_text()  # reading the file is part of both
            assert raw
            assert np.fromstring(text, dtype=np.float64, sep=" ").size == N

        t = interleaved({"xml": ours, "fromstring": baseline}, repeat=3, warmup=0)
    report("ltpda_xml_import_1e7_vs_fromstring", t["xml"] / t["fromstring"], "<= 3",
           f"xml {t['xml']:.2f} s, file read + fromstring {t['fromstring']:.2f} s")


if __name__ == "__main__":
    main()
