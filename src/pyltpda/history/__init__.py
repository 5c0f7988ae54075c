"""History: immutable content-addressed nodes, the operation registry, scripts and rebuild."""

from pyltpda.history.history import History, Step
from pyltpda.history.node import ArrayRef, Node
from pyltpda.history.rebuild import Verification, rebuild, verify
from pyltpda.history.registry import Operation, describe, get_operation, operation, operations

__all__ = ["ArrayRef", "History", "Node", "Operation", "Step", "Verification", "describe",
           "get_operation", "operation", "operations", "rebuild", "verify"]
