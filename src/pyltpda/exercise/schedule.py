"""The exercise's mission schedule, its secret truth and where the truth is sealed.

The generator draws the "true" physical parameters from a seeded prior around the nominal LPF
values (docs/references.md, *Operational exercises*), stores them **sealed**: outside the
repository the analysis reads, in a separate SQLite file (or, on PostgreSQL, in a table that
the reader and writer roles cannot select), and publishes only a SHA-256 commitment of them in
the telemetry's submission texts.  The analysis opens the sealed store only when asked to
unblind; the commitment then proves that the truth was not changed after the analysis.
"""

from __future__ import annotations

import hashlib
import json
import os
import sqlite3
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pyltpda.errors import ParameterError, RepositoryError

__all__ = ["FIT_PARAMETERS", "PRIOR", "REALISTIC", "Day", "Truth", "default_schedule",
           "draw_truth", "open_truth", "read_truth", "seal_truth", "truth_commitment"]

#: The parameters the exercise hides and the analysis estimates (the LTPDA training's five).
FIT_PARAMETERS: tuple[str, ...] = ("FEEPS_XX", "CAPACT_TM2_XX", "IFO_X12X1", "EOM_TM1_STIFF_XX",
                                   "EOM_TM2_STIFF_XX")

#: The prior the truth is drawn from: name -> (nominal value, standard deviation).  Draws are
#: truncated at 2.5 σ (the drag-free loop is only conditionally stable: see docs/lpf.md).
PRIOR: dict[str, tuple[float, float]] = {
    "FEEPS_XX": (1.0, 0.1),
    "CAPACT_TM2_XX": (1.0, 0.1),
    "IFO_X12X1": (1e-4, 2e-4),
    "EOM_TM1_STIFF_XX": (1.935e-6, 0.3e-6),
    "EOM_TM2_STIFF_XX": (2.0e-6, 0.3e-6),
}

#: What ``realistic=True`` adds to the generator's model and the analysis model lacks: an S12
#: cross-talk (x12 -> x1), readout delays 0.05 s longer than the nominal 0.3 s, and a weak
#: quadratic nonlinearity of TM2's capacitive actuation (applied force F + CAPACT_TM2_NL·F², in
#: N⁻¹: 5e6 N⁻¹ × the x12 injection's 3.8e-10 N peak force is a 0.2 % gain error at the peaks,
#: measured to move the CAPACT_TM2_XX estimate by ~9σ on its own).  Each biases the fit (the
#: report shows how much).
REALISTIC: dict[str, float] = {"IFO_X1X12": 3e-4, "DELAY_X1": 0.35, "DELAY_X12": 0.35,
                               "CAPACT_TM2_NL": 5e6}

MISSION_START = "2016-03-01T00:00:00"


@dataclass(frozen=True)
class Day:
    """One day of the mission schedule.

    ``kind`` is ``"noise"`` (noise only), ``"x1"`` or ``"x12"`` (the system-identification sine
    train injected on ``GUIDANCE.ifo_x1`` / ``GUIDANCE.ifo_x12`` after a noise-only stretch of
    ``pre`` seconds, followed by ``post`` seconds of quiet for the loop to come back to rest: the
    slowest closed-loop modes decay with time constants up to ~2500 s, and the DFT of the record
    equals H·s only when the injection's response has died out — at these signal-to-noise ratios
    (σ/value ~ 1e-5) 5000 s left pulls of 20) or ``"long"``
    (the long noise run converted to Δg).  ``nsecs`` is the length of noise-only days.
    """

    index: int
    kind: str
    nsecs: float = 0.0
    pre: float = 0.0
    gaps: float = 100.0
    post: float = 20000.0

    @property
    def label(self) -> str:
        return f"day{self.index}"

    @property
    def title(self) -> str:
        what = {"noise": "noise-only run", "x1": "x1 system-identification injection",
                "x12": "x12 system-identification injection", "long": "long noise run"}[self.kind]
        return f"Day {self.index}: {what}"


def default_schedule(*, days: int = 4, duration: float = 1.0) -> list[Day]:
    """The mission schedule: noise only, x1 injection, x12 injection, a long noise run.

    Parameters
    ----------
    days : int
        At least 4; days beyond the fourth repeat the long noise run (more Δg data).
    duration : float
        Scales the noise-only stretches (1 = 40 000 s noise day, 100 000 s long run; the
        injections keep their fixed 7 × 1200 s bursts).

    Returns
    -------
    list of Day

    Examples
    --------
    >>> from pyltpda.exercise import default_schedule
    >>> [(d.index, d.kind) for d in default_schedule()]
    [(1, 'noise'), (2, 'x1'), (3, 'x12'), (4, 'long')]
    >>> default_schedule(days=5, duration=0.5)[-1].nsecs
    50000.0
    """
    if int(days) != days or days < 4:
        raise ParameterError(f"exercise: {days=} must be an integer >= 4 (noise, x1, x12, long)")
    if not duration > 0:
        raise ParameterError(f"exercise: {duration=} must be > 0")
    out = [Day(1, "noise", nsecs=40000.0 * duration),
           Day(2, "x1", pre=2000.0),
           Day(3, "x12", pre=2000.0),
           Day(4, "long", nsecs=100000.0 * duration)]
    out += [Day(k, "long", nsecs=100000.0 * duration) for k in range(5, int(days) + 1)]
    return out


@dataclass(frozen=True)
class Truth:
    """The sealed truth of one exercise: parameters, noise, the injected Δg ASD."""

    exercise: str
    seed: int
    parameters: dict[str, float]
    realistic: dict[str, float] = field(default_factory=dict)
    noise: str = "2016"
    #: The ASD of the injected differential force noise per unit mass (f2/m2 - f1/m1) of the long
    #: runs, with the Δg estimator's bins: frequencies and values.
    dg_f: list[float] = field(default_factory=list)
    dg_asd: list[float] = field(default_factory=list)

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True, separators=(",", ":"))

    @classmethod
    def from_json(cls, text: str) -> Truth:
        d = json.loads(text)
        return cls(**d)


def truth_commitment(truth: Truth) -> str:
    """SHA-256 of the truth's canonical JSON: published with the telemetry, checked on unblinding."""
    return hashlib.sha256(truth.to_json().encode()).hexdigest()


def draw_truth(seed: int, *, names: Sequence[str] = FIT_PARAMETERS,
               prior: Mapping[str, tuple[float, float]] = PRIOR) -> dict[str, float]:
    """Draw the true parameters from the truncated normal prior (seeded).

    Parameters
    ----------
    seed : int
        The exercise seed (the truth uses its own child stream of it).
    names : sequence of str
        Which parameters.
    prior : mapping
        name -> (nominal, sigma).

    Returns
    -------
    dict
        name -> value.

    Examples
    --------
    >>> from pyltpda.exercise import draw_truth
    >>> t = draw_truth(1)
    >>> list(t) == list(FIT_PARAMETERS), round(t["FEEPS_XX"], 4), draw_truth(1) == t
    (True, 0.9844, True)
    """
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x7A17]))
    out = {}
    for name in names:
        mu, sd = prior[name]
        z = rng.normal()
        while abs(z) > 2.5:
            z = rng.normal()
        out[name] = float(mu + sd * z)
    return out


# -- the sealed store --------------------------------------------------------------------------

_PG_SCHEMA = "pyltpda_sealed"
_PG_TABLE = f"{_PG_SCHEMA}.exercise_truth"


def _is_pg(where: str) -> bool:
    return str(where).startswith(("postgresql:", "postgres:"))


def seal_truth(where: str | os.PathLike[str], truth: Truth) -> str:
    """Store the truth sealed; returns its commitment.

    ``where`` is a file path (a separate SQLite database, created with mode 0600) or a
    PostgreSQL URL: the truth goes into ``pyltpda_sealed.exercise_truth``, a schema on which
    PUBLIC (hence the repository's reader and writer roles) has no privilege; only the role that
    creates it (the generator) can read it.
    """
    commitment = truth_commitment(truth)
    if _is_pg(str(where)):
        from sqlalchemy import text

        engine = _pg_engine(str(where))
        with engine.begin() as conn:
            conn.execute(text(f"CREATE SCHEMA IF NOT EXISTS {_PG_SCHEMA}"))
            conn.execute(text(f"CREATE TABLE IF NOT EXISTS {_PG_TABLE} (exercise TEXT PRIMARY KEY, "
                              "payload TEXT NOT NULL, sha256 TEXT NOT NULL)"))
            conn.execute(text(f"REVOKE ALL ON SCHEMA {_PG_SCHEMA} FROM PUBLIC"))
            conn.execute(text(f"REVOKE ALL ON {_PG_TABLE} FROM PUBLIC"))
            for role in ("pyltpda_reader", "pyltpda_writer"):
                exists = conn.execute(text("SELECT 1 FROM pg_roles WHERE rolname = :r"), {"r": role}).first()
                if exists:
                    conn.execute(text(f"REVOKE ALL ON {_PG_TABLE} FROM {role}"))
            conn.execute(text(f"DELETE FROM {_PG_TABLE} WHERE exercise = :e"), {"e": truth.exercise})
            conn.execute(text(f"INSERT INTO {_PG_TABLE} VALUES (:e, :p, :h)"),
                         {"e": truth.exercise, "p": truth.to_json(), "h": commitment})
        engine.dispose()
        return commitment
    path = Path(where)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_CREAT | os.O_RDWR, 0o600)
    os.close(fd)
    with sqlite3.connect(path) as db:
        db.execute("CREATE TABLE IF NOT EXISTS exercise_truth (exercise TEXT PRIMARY KEY, "
                   "payload TEXT NOT NULL, sha256 TEXT NOT NULL)")
        db.execute("INSERT OR REPLACE INTO exercise_truth VALUES (?, ?, ?)",
                   (truth.exercise, truth.to_json(), commitment))
    return commitment


def _pg_engine(url: str) -> Any:
    from pyltpda.repository.engine import make_engine, resolve_url

    return make_engine(resolve_url(url), must_exist=False)


def read_truth(where: str | os.PathLike[str], exercise: str, *, commitment: str | None = None) -> Truth:
    """Unblind: read the sealed truth of ``exercise`` (and check it against ``commitment``).

    Raises
    ------
    RepositoryError
        When the store cannot be read (on PostgreSQL: the server refuses the connected role),
        holds no truth for this exercise, or the truth does not match the published commitment.
    """
    if _is_pg(str(where)):
        from sqlalchemy import text
        from sqlalchemy.exc import SQLAlchemyError

        engine = _pg_engine(str(where))
        try:
            with engine.connect() as conn:
                row = conn.execute(text(f"SELECT payload, sha256 FROM {_PG_TABLE} WHERE exercise = :e"),
                                   {"e": exercise}).first()
        except SQLAlchemyError as exc:
            raise RepositoryError(f"unblind: the sealed truth cannot be read with this role "
                                  f"({type(exc.orig).__name__ if hasattr(exc, 'orig') else type(exc).__name__})"
                                  ) from exc
        finally:
            engine.dispose()
    else:
        path = Path(where)
        if not path.exists():
            raise RepositoryError(f"unblind: no sealed truth at {str(path)!r}")
        with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as db:
            row = db.execute("SELECT payload, sha256 FROM exercise_truth WHERE exercise = ?",
                             (exercise,)).fetchone()
    if row is None:
        raise RepositoryError(f"unblind: the sealed store holds no truth for exercise={exercise!r}")
    truth = Truth.from_json(row[0])
    if truth_commitment(truth) != row[1] or (commitment is not None and row[1] != commitment):
        raise RepositoryError(f"unblind: the sealed truth of exercise={exercise!r} does not match "
                              "the commitment published with its telemetry")
    return truth


def open_truth(where: str | os.PathLike[str] | None) -> str | None:
    """Normalise a truth location (None stays None)."""
    return None if where is None else str(where)
