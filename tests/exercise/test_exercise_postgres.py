"""The exercise on two "sites" sharing a PostgreSQL repository, with two database users: the server
itself refuses the analyst the sealed truth (acceptance 4)."""

from __future__ import annotations

import numpy as np
import psycopg
import pytest

import pyltpda as lt
from pyltpda.errors import RepositoryError
from pyltpda.exercise import analyse, generate, read_truth
from pyltpda.repository.engine import grant_role

pytestmark = [pytest.mark.postgres, pytest.mark.xdist_group("repository")]


def test_generator_and_analyst_roles(pg_server, tmp_path):
    url = pg_server.new_database()
    dbname = url.split("@/", 1)[1].split("?", 1)[0]
    lt.Repository.init(url).close()
    gen, ana = f"gen_{dbname}", f"ana_{dbname}"
    for user in (gen, ana):
        pg_server.execute(f'CREATE ROLE "{user}" LOGIN')
        grant_role(url, user, "writer")
    pg_server.execute(f'GRANT CREATE ON DATABASE "{dbname}" TO "{gen}"')   # for the sealed schema
    gen_url, ana_url = pg_server.url(dbname, user=gen), pg_server.url(dbname, user=ana)

    g = generate(gen_url, gen_url, seed=5, duration=0.5, exercise="pg-week", progress=False)
    assert [(d.day.kind, d.which) for d in g.deliveries] == [
        (k, w) for w in ("quick", "full") for k in ("noise", "x1", "x12", "long")]

    # the server refuses the analyst's role the sealed table, whatever the client does
    with pytest.raises(RepositoryError, match="cannot be read with this role"):
        read_truth(ana_url, "pg-week")
    with psycopg.connect(host=str(pg_server.dir), user=ana, dbname=dbname) as conn, \
            pytest.raises(psycopg.errors.InsufficientPrivilege):
        conn.execute("SELECT payload FROM pyltpda_sealed.exercise_truth")
    # nor can the analyst grant itself access (it does not own the table)
    with psycopg.connect(host=str(pg_server.dir), user=ana, dbname=dbname) as conn, \
            pytest.raises(psycopg.errors.InsufficientPrivilege):
        conn.execute(f'GRANT SELECT ON pyltpda_sealed.exercise_truth TO "{ana}"')

    a = analyse(ana_url, "pg-week", mcmc=False, progress=False)
    repo = lt.Repository(ana_url)
    try:
        recs = repo.query(keywords=["exercise-pg-week", "result"])
        assert {r.name for r in recs} >= {"sysid linear", "crb", "delta_g ASD"}
        tele = repo.query(keywords=["exercise-pg-week", "telemetry"])
        assert {r.submitter for r in tele} and len(tele) == 2 * (4 * 4 + 2)  # quick and full
    finally:
        repo.close()

    truth = read_truth(gen_url, "pg-week", commitment=a.commitment)   # unblinding: the generator's grant
    true = np.array([truth.parameters[n] for n in a.linear.names])
    pulls = (a.linear.values - true) / a.linear.std
    # N(0, 1) pulls: |z| < 4 for all five fails with probability 3e-4
    assert np.all(np.abs(pulls) < 4), pulls
