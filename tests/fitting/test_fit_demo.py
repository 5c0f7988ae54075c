"""The fitting part of `pyltpda demo` passes its checks and writes its corner plot."""

from pyltpda.demos import PARTS, DemoContext
from pyltpda.demos import fitting as part


def test_demo_part(tmp_path):
    ctx = DemoContext(output=tmp_path)
    part.run(ctx)
    assert not ctx.failures, ctx.failures
    assert (tmp_path / "fitting_corner.png").stat().st_size > 5000
    assert (tmp_path / "fitting_ringdown.png").stat().st_size > 5000
    assert ctx.objects["sysid_mcmc"].chains.shape == (2, 2000, 2)
    assert PARTS.index("fitting") < PARTS.index("repository")
