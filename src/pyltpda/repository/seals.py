"""Checksums ("seals") of the repository rows that are not content-addressed.

Arrays, parameters and history nodes are stored under the SHA-256 of their
content, and an object row under the SHA-256 of its payload
(``objects.content_sha256``).  What is left — a submission's fields, its
keywords and members, and a history node's provenance (time, package
version, which are outside its id) — is sealed here, so that ``fsck`` sees
any row changed behind the payload's back:

* ``collections.content_sha256`` covers every field of the submission (the
  server-set ``submitted`` and ``db_user`` included), its keywords and its
  members, each as the member's uuid and payload checksum (so a renamed uuid
  or a re-pointed member breaks the seal);
* ``nodes.seal`` covers a node's id, time and package version.

A seal is a plain SHA-256: it detects corruption and tampering by anyone who
does not also recompute it.  Who may write rows at all is the database's
business (roles, triggers; see ``docs/security.md``).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Mapping
from datetime import datetime
from typing import Any

from pyltpda.history.node import canonical_json

__all__ = ["COLLECTION_FIELDS", "collection_seal", "node_seal", "timestamp"]

#: The collection columns covered by its seal (all but ``id`` and the seal itself).
COLLECTION_FIELDS = ("submitted", "submitter", "db_user", "host", "os", "package_version",
                     "experiment_title", "experiment_description", "analysis_description", "quantity",
                     "reference_ids", "additional_authors", "additional_comments", "search")


def timestamp(value: Any) -> str:
    """A stored submission time as text, to the microsecond (naive UTC)."""
    if isinstance(value, str):  # as SQLite stores it, when read without the column's type
        try:
            value = datetime.fromisoformat(value)
        except ValueError:
            return value
    if isinstance(value, datetime):
        return value.replace(tzinfo=None).isoformat(sep="T", timespec="microseconds")
    return str(value)


def collection_seal(fields: Mapping[str, Any] | Any, keywords: Iterable[str],
                    members: Iterable[tuple[str, str]]) -> str:
    """The seal of a collection: ``fields`` (by :data:`COLLECTION_FIELDS`), keywords, members.

    ``members`` are (uuid, content_sha256) pairs in position order.
    """
    content = {k: (timestamp(fields[k]) if k == "submitted" else fields.get(k)) for k in COLLECTION_FIELDS}
    content["keywords"] = sorted(keywords)
    content["members"] = [[u, s] for u, s in members]
    return hashlib.sha256(canonical_json(content).encode()).hexdigest()


def node_seal(node_id: str, package_version: str, time: str) -> str:
    """The seal of a history node's provenance (its id, package version and time)."""
    text = canonical_json({"id": node_id, "package_version": package_version, "time": time})
    return hashlib.sha256(text.encode()).hexdigest()
