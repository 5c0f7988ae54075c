"""Plot tests: every figure is rendered to PNG, then what was drawn is checked (artists, data,
labels, scales, limits), never pixels."""

import io

import pytest


@pytest.fixture
def render():
    def _render(fig):
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
        data = buf.getvalue()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 2000
        return fig

    return _render
