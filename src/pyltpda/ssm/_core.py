"""The structure of a block state-space model and the pure operations on it.

:class:`Core` is a light, unrecorded value: matrices, timestep, blocks and
parameters.  Every structural operation (append, assemble, select, series,
parallel, minreal) is a function from cores to a core; the recorded
operations in :mod:`pyltpda.ssm.operations` wrap them, and
``SSM.set_parameters`` replays them without recording anything.

Assembly works on sparse matrices, so its cost grows with the number of
non-zero coefficients, not with the square of the model size.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import astropy.units as u
import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import splu

from pyltpda.errors import InvalidObjectError, ParameterError, ParameterTypeError, UnitsError
from pyltpda.ssm.blocks import (
    Block,
    Parameter,
    addresses,
    block_sizes,
    resolve,
    subset_blocks,
)
from pyltpda.units import display_unit
from pyltpda.validation import in_units

__all__ = ["Core", "append", "assemble", "check_core", "minreal", "parallel", "select", "series"]


@dataclass(frozen=True, eq=False)
class Core:
    """Matrices and block structure of an LTI model (no history, no validation)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    timestep: float
    inputs: tuple[Block, ...]
    states: tuple[Block, ...]
    outputs: tuple[Block, ...]
    params: Mapping[str, Parameter] = field(default_factory=dict)

    def __reduce__(self) -> tuple[Any, ...]:
        # ``params`` may be a read-only mapping proxy, which pickle refuses: send a plain dict (a
        # fitted model's fixed blocks go to the MCMC chain processes this way)
        return (Core, (self.A, self.B, self.C, self.D, self.timestep, self.inputs, self.states,
                       self.outputs, dict(self.params)))

    @property
    def nstates(self) -> int:
        return self.A.shape[0]

    @property
    def ninputs(self) -> int:
        return self.B.shape[1]

    @property
    def noutputs(self) -> int:
        return self.C.shape[0]


def _matrix(value: object, name: str, shape: tuple[int, int]) -> np.ndarray:
    if value is None:
        arr = np.zeros(shape)
    else:
        arr = np.asarray(value)
        if arr.dtype.kind not in "biuf":
            raise InvalidObjectError(f"{name} must be a real numeric matrix, got dtype {arr.dtype}")
        arr = np.array(arr, dtype=np.float64)
        if arr.ndim == 0 and shape == (1, 1):
            arr = arr.reshape(1, 1)
        if arr.ndim == 1 and arr.size == shape[0] * shape[1]:
            arr = arr.reshape(shape)
        if arr.size == 0:
            arr = arr.reshape(shape)
    if arr.shape != shape:
        raise InvalidObjectError(f"{name} has shape {arr.shape} but the blocks need {shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = (int(k) for k in np.argwhere(bad)[0])
        raise InvalidObjectError(f"{name} contains a non-finite value {float(arr[i, j])!r} at [{i}, {j}]")
    arr.flags.writeable = False
    return arr


def make_core(A: object, B: object, C: object, D: object, *, timestep: float,
              inputs: tuple[Block, ...], states: tuple[Block, ...], outputs: tuple[Block, ...],
              params: Mapping[str, Parameter] | None = None) -> Core:
    """Validate shapes, finiteness and the timestep and build a :class:`Core`."""
    n, m, p = block_sizes(states), block_sizes(inputs), block_sizes(outputs)
    if isinstance(timestep, bool | np.bool_):
        raise ParameterTypeError(f"timestep={timestep!r} must be a number (0 for continuous), not a bool")
    try:
        dt = float(timestep)
    except (TypeError, ValueError):
        raise ParameterError(f"timestep={timestep!r} must be a number (0 for continuous)") from None
    if not np.isfinite(dt) or dt < 0:
        raise ParameterError(f"timestep={timestep!r} must be 0 (continuous) or a positive time step in s")
    return Core(_matrix(A, "A", (n, n)), _matrix(B, "B", (n, m)), _matrix(C, "C", (p, n)),
                _matrix(D, "D", (p, m)), dt, tuple(inputs), tuple(states), tuple(outputs),
                dict(params or {}))


def check_core(core: Core) -> None:
    """Raise when a core built by a builder has inconsistent shapes or non-finite values."""
    make_core(core.A, core.B, core.C, core.D, timestep=core.timestep, inputs=core.inputs,
              states=core.states, outputs=core.outputs, params=core.params)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.float64)
    if a.flags.writeable:
        a.flags.writeable = False
    return a


def _dense(m: sp.spmatrix | np.ndarray) -> np.ndarray:
    if sp.issparse(m):
        return _readonly(m.toarray())  # type: ignore[union-attr]
    return _readonly(np.asarray(m))


def _check_timesteps(cores: Sequence[Core], what: str) -> float:
    dts = [c.timestep for c in cores]
    if any(abs(d - dts[0]) > 1e-12 * max(abs(dts[0]), 1e-300) for d in dts):
        listing = ", ".join(f"{d!r}" for d in dts)
        raise ParameterError(f"{what}: models have different timesteps ({listing} s); "
                             "discretize them to the same timestep first")
    return dts[0]


def _unique_blocks(groups: Sequence[Sequence[Block]], kind: str, what: str) -> tuple[Block, ...]:
    seen: dict[str, int] = {}
    out: list[Block] = []
    for k, blocks in enumerate(groups):
        for b in blocks:
            if b.name in seen:
                raise ParameterError(f"{what}: duplicate {kind} block {b.name!r} in models "
                                     f"{seen[b.name]} and {k}")
            seen[b.name] = k
            out.append(b)
    return tuple(out)


def _merge_params(cores: Sequence[Core]) -> dict[str, Parameter]:
    out: dict[str, Parameter] = {}
    for c in cores:
        for name, p in c.params.items():
            out.setdefault(name, p)
    return out


def _blockdiag(mats: Sequence[np.ndarray]) -> sp.csr_matrix:
    """Sparse block-diagonal matrix built in one go from the non-zeros of each block."""
    rows_l, cols_l, vals_l = [], [], []
    r = c = 0
    for m in mats:
        i, j = np.nonzero(m)
        rows_l.append(i + r)
        cols_l.append(j + c)
        vals_l.append(m[i, j])
        r += m.shape[0]
        c += m.shape[1]
    if not rows_l:
        return sp.csr_matrix((r, c))
    return sp.csr_matrix((np.concatenate(vals_l), (np.concatenate(rows_l), np.concatenate(cols_l))),
                         shape=(r, c))


def append(cores: Sequence[Core], what: str = "append") -> Core:
    """Models side by side (block-diagonal), nothing connected; all block names distinct."""
    if not cores:
        raise ParameterError(f"{what}: give at least one model")
    dt = _check_timesteps(cores, what)
    inputs = _unique_blocks([c.inputs for c in cores], "input", what)
    states = _unique_blocks([c.states for c in cores], "state", what)
    outputs = _unique_blocks([c.outputs for c in cores], "output", what)
    return Core(_readonly(_blockdiag_dense([c.A for c in cores])),
                _readonly(_blockdiag_dense([c.B for c in cores])),
                _readonly(_blockdiag_dense([c.C for c in cores])),
                _readonly(_blockdiag_dense([c.D for c in cores])),
                dt, inputs, states, outputs, _merge_params(cores))


def _same_units(a: object, b: object) -> bool:
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False


def _block_ranges(blocks: Sequence[Block], offset: int) -> list[tuple[Block, int]]:
    out = []
    for b in blocks:
        out.append((b, offset))
        offset += len(b)
    return out


def _assembly_plan(cores: Sequence[Core], connect: Sequence[Sequence[str]] | None) -> _Plan:
    """How ``cores`` connect: depends on their blocks only (names, ports, units), not on numbers."""
    what = "assemble"
    states = _unique_blocks([c.states for c in cores], "state", what)
    outputs = _unique_blocks([c.outputs for c in cores], "output", what)

    # Global input and output port numbering (model order).
    in_ranges: list[tuple[int, Block, int]] = []   # (model, block, first global input index)
    out_ranges: dict[str, tuple[int, Block, int]] = {}
    m_off = p_off = 0
    for k, c in enumerate(cores):
        for b, off in _block_ranges(c.inputs, m_off):
            in_ranges.append((k, b, off))
        for b, off in _block_ranges(c.outputs, p_off):
            out_ranges[b.name] = (k, b, off)
        m_off += c.ninputs
        p_off += c.noutputs
    m_tot, p_tot = m_off, p_off

    source = np.full(m_tot, -1, dtype=np.int64)   # output index feeding each input, -1 = external
    for k, b, off in in_ranges:
        hit = out_ranges.get(b.name)
        if hit is None or hit[0] == k:
            continue
        ko, bo, ooff = hit
        if len(b) != len(bo):
            raise ParameterError(
                f"{what}: input block {b.name!r} of model {k} has {len(b)} ports "
                f"{list(b.port_names)} but output block {bo.name!r} of model {ko} has {len(bo)} "
                f"ports {list(bo.port_names)}")
        out_index = {p.name.lower(): i for i, p in enumerate(bo.ports)}
        for i, p in enumerate(b.ports):
            j = out_index.get(p.name.lower())
            if j is None:
                raise ParameterError(
                    f"{what}: input port {b.name}.{p.name} of model {k} has no output port of the "
                    f"same name in block {bo.name} of model {ko} (ports: {list(bo.port_names)})")
            q = bo.ports[j]
            if not _same_units(p.units, q.units):
                raise UnitsError(
                    f"{what}: units differ between output {bo.name}.{q.name} "
                    f"[{display_unit(q.units)}] of model {ko} and input {b.name}.{p.name} "
                    f"[{display_unit(p.units)}] of model {k}")
            source[off + i] = ooff + j

    # Explicit connections ("OUT.port", "IN.port"); an input name may match several models' inputs.
    if connect:
        all_out = [b for c in cores for b in c.outputs]
        for pair in connect:
            if not isinstance(pair, list | tuple) or len(pair) != 2:
                raise ParameterError(f"{what}: connect entry {pair!r} must be (output, input)")
            oname, iname = pair
            oidx = resolve(oname, all_out, "output")
            matched = False
            for _k, b, off in in_ranges:
                try:
                    iidx = resolve(iname, [b], "input")
                except ParameterError:
                    continue
                if len(iidx) != len(oidx):
                    raise ParameterError(f"{what}: connect {oname!r} ({len(oidx)} ports) to "
                                         f"{iname!r} ({len(iidx)} ports): port counts differ")
                for ii, oo in zip(iidx, oidx, strict=True):
                    pin, pout = b.ports[ii], _port_at(all_out, oo)
                    if not _same_units(pin.units, pout.units):
                        raise UnitsError(f"{what}: connect {oname!r} [{display_unit(pout.units)}] to "
                                         f"{iname!r} [{display_unit(pin.units)}]: units differ")
                    source[off + ii] = oo
                matched = True
            if not matched:
                all_in = [b for _, b, _ in in_ranges]
                resolve(iname, all_in, "input")  # raises with the closest names

    # External inputs: unconnected input blocks, merged by name (identical ports required).
    ext_blocks: list[Block] = []
    ext_index: dict[str, int] = {}
    ext_col = np.full(m_tot, -1, dtype=np.int64)
    for k, b, off in in_ranges:
        free = [i for i in range(len(b)) if source[off + i] < 0]
        if not free:
            continue
        fb = Block(b.name, [b.ports[i] for i in free], b.description) if len(free) < len(b) else b
        if fb.name in ext_index:
            start = sum(len(x) for x in ext_blocks[:ext_index[fb.name]])
            other = ext_blocks[ext_index[fb.name]]
            if [p.name.lower() for p in other.ports] != [p.name.lower() for p in fb.ports] or not all(
                    _same_units(p.units, q.units) for p, q in zip(other.ports, fb.ports, strict=True)):
                raise ParameterError(f"{what}: models share the unconnected input block {fb.name!r} "
                                     f"with different ports ({_ports_text(other)} vs "
                                     f"{_ports_text(fb)} in model {k})")
        else:
            ext_index[fb.name] = len(ext_blocks)
            start = sum(len(x) for x in ext_blocks)
            ext_blocks.append(fb)
        for j, i in enumerate(free):
            ext_col[off + i] = start + j
    m_ext = sum(len(b) for b in ext_blocks)

    conn = np.flatnonzero(source >= 0)
    free_rows = np.flatnonzero(ext_col >= 0)
    for arr in (conn, source, free_rows, ext_col):
        arr.flags.writeable = False  # shared by every assembly with this plan
    return _Plan(states, outputs, tuple(ext_blocks), conn, source, free_rows, ext_col, m_tot, p_tot, m_ext)


@dataclass(frozen=True, eq=False)
class _Plan:
    states: tuple[Block, ...]
    outputs: tuple[Block, ...]
    inputs: tuple[Block, ...]
    conn: np.ndarray
    source: np.ndarray
    free_rows: np.ndarray
    ext_col: np.ndarray
    m_tot: int
    p_tot: int
    m_ext: int


# Assembly plans by the identity of the cores' block tuples (a builder's cores share its spec's
# blocks, so re-evaluating a model with other parameter values re-uses the plan); each entry keeps
# the tuples alive, so that an identity cannot be re-used by other blocks while it is cached.
_PLANS: dict[Any, tuple[tuple[Any, ...], _Plan]] = {}
_PLANS_SIZE = 256


def _plan_for(cores: Sequence[Core], connect: Sequence[Sequence[str]] | None) -> _Plan:
    blocks = tuple(b for c in cores for b in (c.inputs, c.states, c.outputs))
    try:
        conn_key = tuple(tuple(pair) for pair in connect) if connect else ()
        key = (tuple(id(b) for b in blocks), conn_key)
        hash(key)
    except TypeError:  # an odd connect entry: no caching, the plan reports it
        return _assembly_plan(cores, connect)
    hit = _PLANS.get(key)
    if hit is not None and all(a is b for a, b in zip(hit[0], blocks, strict=True)):
        return hit[1]
    plan = _assembly_plan(cores, connect)
    if len(_PLANS) >= _PLANS_SIZE:
        _PLANS.pop(next(iter(_PLANS)))
    _PLANS[key] = (blocks, plan)
    return plan


def assemble(cores: Sequence[Core], connect: Sequence[Sequence[str]] | None = None) -> Core:
    """Connect input blocks to the output blocks of the same name in other models.

    See :func:`pyltpda.ssm.assemble` for the rules.  Works on sparse matrices.  The structure
    (which port feeds which) is worked out once per set of blocks and cached; re-evaluating
    the same blocks with other numbers only redoes the algebra.
    """
    what = "assemble"
    if not cores:
        raise ParameterError(f"{what}: give at least one model")
    dt = _check_timesteps(cores, what)
    plan = _plan_for(cores, connect)
    conn, source, free_rows, ext_col = plan.conn, plan.source, plan.free_rows, plan.ext_col
    m_tot, p_tot, m_ext = plan.m_tot, plan.p_tot, plan.m_ext


    n_tot = sum(c.nstates for c in cores)
    if n_tot + m_tot + p_tot <= _DENSE_LIMIT:
        Acl, Bcl, Ccl, Dcl = _close_dense(cores, conn, source, free_rows, ext_col, m_tot, p_tot, m_ext,
                                          what)
    else:
        Acl, Bcl, Ccl, Dcl = _close_sparse(cores, conn, source, free_rows, ext_col, m_tot, p_tot,
                                           m_ext, what)
    return Core(_dense(Acl), _dense(Bcl), _dense(Ccl), _dense(Dcl), dt, plan.inputs, plan.states,
                plan.outputs, _merge_params(cores))


#: Models with fewer rows + columns than this are assembled with dense algebra (less overhead).
_DENSE_LIMIT = 300


def _singular(what: str, detail: str = "") -> ParameterError:
    return ParameterError(f"{what}: the algebraic loop is singular: I - D_loop cannot be inverted "
                          f"(a feed-through loop with gain 1){detail}")


# The feed-through loops I − D_loop already checked (fits re-evaluate a model whose feed-through
# rarely depends on the fitted parameters): the matrix's bytes → its condition number is fine.
_REGULAR: dict[tuple[tuple[int, ...], bytes], bool] = {}


def _regular(F: np.ndarray) -> bool:
    key = (F.shape, F.tobytes())
    ok = _REGULAR.get(key)
    if ok is None:
        ok = not bool(np.linalg.cond(F) > 1e12)
        if len(_REGULAR) >= 256:
            _REGULAR.pop(next(iter(_REGULAR)))
        _REGULAR[key] = ok
    return ok


def _close_dense(cores, conn, source, free_rows, ext_col, m_tot, p_tot, m_ext, what):
    A = _blockdiag_dense([c.A for c in cores])
    B = _blockdiag_dense([c.B for c in cores])
    C = _blockdiag_dense([c.C for c in cores])
    D = _blockdiag_dense([c.D for c in cores])
    PC = np.zeros((m_tot, C.shape[1]))
    PD = np.zeros((m_tot, D.shape[1]))
    PC[conn] = C[source[conn]]
    PD[conn] = D[source[conn]]
    R = np.zeros((m_tot, m_ext))
    R[free_rows, ext_col[free_rows]] = 1.0
    if PD.any():
        F = np.eye(m_tot) - PD
        if not _regular(F):
            raise _singular(what)
        G = np.linalg.solve(F, PC)
        H = np.linalg.solve(F, R)
    else:
        G, H = PC, R
    return A + B @ G, B @ H, C + D @ G, D @ H


def _close_sparse(cores, conn, source, free_rows, ext_col, m_tot, p_tot, m_ext, what):
    A = _blockdiag([c.A for c in cores])
    B = _blockdiag([c.B for c in cores])
    C = _blockdiag([c.C for c in cores])
    D = _blockdiag([c.D for c in cores])
    P = sp.csr_matrix((np.ones(conn.size), (conn, source[conn])), shape=(m_tot, p_tot))
    R = sp.csr_matrix((np.ones(free_rows.size), (free_rows, ext_col[free_rows])), shape=(m_tot, m_ext))
    PD = (P @ D).tocsr()
    PD.eliminate_zeros()
    PC = (P @ C).tocsr()
    if PD.nnz:
        F = (sp.identity(m_tot, format="csc") - PD).tocsc()
        try:
            lu = splu(F)
        except RuntimeError:
            raise _singular(what) from None
        diag = np.abs(lu.U.diagonal())
        if diag.size and (diag.min() <= 1e-12 * max(diag.max(), 1.0)):
            raise _singular(what, f" (smallest pivot {diag.min():.3g})")
        G = sp.csr_matrix(lu.solve(PC.toarray())) if PC.shape[1] else sp.csr_matrix(PC.shape)
        H = sp.csr_matrix(lu.solve(R.toarray())) if R.shape[1] else sp.csr_matrix(R.shape)
    else:
        G, H = PC, R
    return A + B @ G, B @ H, C + D @ G, D @ H


def _blockdiag_dense(mats: Sequence[np.ndarray]) -> np.ndarray:
    rows = sum(m.shape[0] for m in mats)
    cols = sum(m.shape[1] for m in mats)
    out = np.zeros((rows, cols))
    r = c = 0
    for m in mats:
        out[r:r + m.shape[0], c:c + m.shape[1]] = m
        r += m.shape[0]
        c += m.shape[1]
    return out


def _ports_text(b: Block) -> str:
    return ", ".join(f"{p.name} [{display_unit(p.units)}]" for p in b.ports)


def _port_at(blocks: Sequence[Block], index: int):
    for b in blocks:
        if index < len(b):
            return b.ports[index]
        index -= len(b)
    raise IndexError(index)


def select(core: Core, inputs: object = None, outputs: object = None, states: object = None) -> Core:
    """Keep only the named input/output/state ports or blocks (block order is kept)."""
    ki = sorted(resolve(inputs, core.inputs, "input", "inputs"))
    ko = sorted(resolve(outputs, core.outputs, "output", "outputs"))
    ks = sorted(resolve(states, core.states, "state", "states"))
    A = core.A[np.ix_(ks, ks)]
    B = core.B[np.ix_(ks, ki)]
    C = core.C[np.ix_(ko, ks)]
    D = core.D[np.ix_(ko, ki)]
    return Core(_readonly(A), _readonly(B), _readonly(C), _readonly(D), core.timestep,
                subset_blocks(core.inputs, ki), subset_blocks(core.states, ks),
                subset_blocks(core.outputs, ko), dict(core.params))


def _check_ports_match(a: Sequence[Block], b: Sequence[Block], what: str, kinds: str) -> None:
    pa = [(x, p) for x in a for p in x.ports]
    pb = [(x, p) for x in b for p in x.ports]
    if len(pa) != len(pb):
        raise ParameterError(f"{what}: {kinds} have {len(pa)} ports ({addresses(a)}) and "
                             f"{len(pb)} ports ({addresses(b)})")
    for (xa, p), (xb, q) in zip(pa, pb, strict=True):
        if not _same_units(p.units, q.units):
            raise UnitsError(f"{what}: {xa.name}.{p.name} [{display_unit(p.units)}] and "
                             f"{xb.name}.{q.name} [{display_unit(q.units)}] have different units")


def series(first: Core, second: Core) -> Core:
    """``first`` feeding ``second``: every output of ``first`` drives the input of ``second``
    in the same position (counts and units must match)."""
    what = "series"
    dt = _check_timesteps([first, second], what)
    _check_ports_match(first.outputs, second.inputs, what, "outputs of the first and inputs of the second")
    states = _unique_blocks([first.states, second.states], "state", what)
    n1, n2 = first.nstates, second.nstates
    A = np.zeros((n1 + n2, n1 + n2))
    A[:n1, :n1] = first.A
    A[n1:, :n1] = second.B @ first.C
    A[n1:, n1:] = second.A
    B = np.vstack([first.B, second.B @ first.D])
    C = np.hstack([second.D @ first.C, second.C])
    D = second.D @ first.D
    return Core(_readonly(A), _readonly(B), _readonly(C), _readonly(D), dt, first.inputs, states,
                second.outputs, _merge_params([first, second]))


def parallel(first: Core, second: Core) -> Core:
    """The sum of two models with the same inputs and outputs (by position, units must match)."""
    what = "parallel"
    dt = _check_timesteps([first, second], what)
    _check_ports_match(first.inputs, second.inputs, what, "the inputs")
    _check_ports_match(first.outputs, second.outputs, what, "the outputs")
    states = _unique_blocks([first.states, second.states], "state", what)
    A = _readonly(_blockdiag_dense([first.A, second.A]))
    B = _readonly(np.vstack([first.B, second.B]))
    C = _readonly(np.hstack([first.C, second.C]))
    D = _readonly(first.D + second.D)
    return Core(A, B, C, D, dt, first.inputs, states, first.outputs, _merge_params([first, second]))


def _krylov_basis(A: np.ndarray, B: np.ndarray, tol: float) -> np.ndarray:
    """Orthonormal basis of span[B, AB, A²B, …] (block Krylov with re-orthogonalisation)."""
    n = A.shape[0]
    Q = np.zeros((n, 0))
    W = B
    while W.shape[1] and Q.shape[1] < n:
        W = W - Q @ (Q.T @ W)
        W = W - Q @ (Q.T @ W)
        U, sv, _ = np.linalg.svd(W, full_matrices=False)
        r = int(np.sum(sv > tol))
        if r == 0:
            break
        Qn = U[:, :r]
        Q = np.hstack([Q, Qn])
        W = A @ Qn
    return Q


def minreal_numerical(core: Core, tol: float | None = None) -> Core:
    """Remove numerically uncontrollable and unobservable states (orthogonal projections).

    The kept coordinates are combinations of the original states: they are
    named ``MINREAL.x1…`` (dimensionless).  ``tol`` (default √eps · scale)
    is the singular-value threshold of the Krylov bases.
    """
    n = core.nstates
    if n == 0:
        return core
    scale = max(float(np.linalg.norm(core.A, 2)), float(np.linalg.norm(core.B, 2)),
                float(np.linalg.norm(core.C, 2)), 1e-300)
    thr = float(tol) if tol else 1.5e-8 * scale
    Q1 = _krylov_basis(core.A, core.B, thr)
    A1, B1, C1 = Q1.T @ core.A @ Q1, Q1.T @ core.B, core.C @ Q1
    Q2 = _krylov_basis(A1.T, C1.T, thr)
    A2, B2, C2 = Q2.T @ A1 @ Q2, Q2.T @ B1, C1 @ Q2
    r = A2.shape[0]
    states = (Block("MINREAL", [f"x{i + 1}" for i in range(r)], "minimal-realisation coordinates"),) \
        if r else ()
    return Core(_readonly(A2), _readonly(B2), _readonly(C2), core.D, core.timestep, core.inputs, states,
                core.outputs, dict(core.params))


def minreal(core: Core, tol: float = 0.0, method: str = "structural") -> Core:
    """Remove the states that are structurally uncontrollable from the inputs or unobservable
    at the outputs (coefficients with ``|a| <= tol`` count as zero).

    Structural: the kept states keep their names and the input/output behaviour
    is unchanged exactly.  ``method="numerical"``: see :func:`minreal_numerical`.
    """
    if method == "numerical":
        return minreal_numerical(core, tol or None)
    if method != "structural":
        raise ParameterError(f"method={method!r} must be 'structural' or 'numerical'")
    n = core.nstates
    if n == 0:
        return core
    A = np.abs(core.A) > tol
    reach = (np.abs(core.B) > tol).any(axis=1)
    obs = (np.abs(core.C) > tol).any(axis=0)
    # x_i drives x_j when A[j, i] != 0.
    for _ in range(n):
        new = reach | (A[:, reach].any(axis=1) if reach.any() else reach)
        if (new == reach).all():
            break
        reach = new
    for _ in range(n):
        new = obs | (A[obs, :].any(axis=0) if obs.any() else obs)
        if (new == obs).all():
            break
        obs = new
    keep = np.flatnonzero(reach & obs).tolist()
    ks = keep
    return Core(_readonly(core.A[np.ix_(ks, ks)]), _readonly(core.B[ks, :]), _readonly(core.C[:, ks]),
                core.D, core.timestep, core.inputs, subset_blocks(core.states, ks), core.outputs,
                dict(core.params))


def discretize_core(core: Core, dt: float, method: str = "internal", antialias: bool = True) -> Core:
    """A continuous core discretised at ``dt`` (see :func:`pyltpda.ssm._linalg.discretize`)."""
    from pyltpda.ssm._linalg import DISCRETIZE_METHODS, discretize

    # bool is an int subclass: float(True) == 1.0 would silently discretise at 1 s
    if isinstance(dt, bool | np.bool_):
        raise ParameterError(f"dt={dt!r} must be a positive time step in s")
    dt = in_units(dt, "dt", u.s)
    try:
        step = float(dt)
    except (TypeError, ValueError):
        raise ParameterError(f"dt={dt!r} must be a positive time step in s") from None
    if not np.isfinite(step) or step <= 0:
        raise ParameterError(f"dt={dt!r} must be a positive time step in s")
    if method not in DISCRETIZE_METHODS:
        raise ParameterError(f"method={method!r} must be one of {', '.join(DISCRETIZE_METHODS)}")
    if core.timestep != 0:
        raise ParameterError(f"the model is already discrete (timestep={core.timestep!r} s); "
                             "discretize a continuous model")
    Ad, Bd, Cd, Dd = discretize(core.A, core.B, core.C, core.D, step, method, bool(antialias))
    return Core(_readonly(Ad), _readonly(Bd), _readonly(Cd), _readonly(Dd), step, core.inputs,
                core.states, core.outputs, dict(core.params))
