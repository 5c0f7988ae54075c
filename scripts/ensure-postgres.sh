#!/usr/bin/env bash
# The repository tests start a real PostgreSQL server (initdb/pg_ctl). Install Debian's server
# when its binaries are missing and we may (root with apt-get); otherwise say what is needed.
set -euo pipefail
have_pg() {
  local bindir
  bindir=$(pg_config --bindir 2>/dev/null || true)
  [ -n "$bindir" ] && [ -x "$bindir/initdb" ] && return 0
  ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1
}
if have_pg; then exit 0; fi
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "installing Debian's postgresql for the repository tests" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq postgresql postgresql-client >/dev/null
  exit 0
fi
echo "PostgreSQL server binaries (initdb, pg_ctl) are missing: install Debian's 'postgresql'" >&2
exit 1
