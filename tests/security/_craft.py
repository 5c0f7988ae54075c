"""Crafting native files as a hostile author would: edit the header, keep every checksum valid."""

from __future__ import annotations

import hashlib
import json
import struct
from typing import Any

from pyltpda.history.node import canonical_json
from pyltpda.io.native import preamble

PRE = struct.Struct("<8sIQQ")
ALIGN = 64


def split(data: bytes) -> tuple[dict[str, Any], bytes]:
    """(header, data section) of a native file."""
    _magic, _version, hoff, hlen = PRE.unpack(data[:PRE.size])
    return json.loads(data[hoff:hoff + hlen]), data[ALIGN:hoff]


def join(header: dict[str, Any] | bytes, blobs: bytes) -> bytes:
    """A file with this header and data section, its header checksum valid."""
    text = header if isinstance(header, bytes) else json.dumps(header).encode()
    pre = preamble(ALIGN + len(blobs), text)
    return pre + b"\0" * (ALIGN - len(pre)) + blobs + text


def node_id(node: dict[str, Any]) -> str:
    """The id pyltpda gives a stored node (the header's JSON form, parameters included)."""
    if node.get("output") is None:
        content = {k: node.get(k) for k in ("op", "output", "params", "parents", "version")}
        return hashlib.sha256(canonical_json(content).encode()).hexdigest()
    call = {k: node[k] for k in ("op", "params", "parents", "version")}
    call_id = hashlib.sha256(canonical_json(call).encode()).hexdigest()
    return hashlib.sha256(canonical_json({"call": call_id, "output": node["output"]}).encode()).hexdigest()


def reseal(header: dict[str, Any]) -> dict[str, Any]:
    """Recompute every node id (parents first) and the references to them, after edits."""
    renamed: dict[str, str] = {}
    params_by_id: dict[str, Any] = {}
    for node in header["nodes"]:
        node["parents"] = [renamed.get(p, p) for p in node["parents"]]
        if "params_of" in node:
            node["params_of"] = renamed.get(node["params_of"], node["params_of"])
            full = {**node, "params": params_by_id[node["params_of"]]}
        else:
            full = node
        new = node_id(full)
        renamed[node["id"]] = new
        node["id"] = new
        params_by_id[new] = full["params"]
    for obj in header["objects"]:
        obj["history"] = renamed.get(obj["history"], obj["history"])
    return header
