"""Adaptive policies as JSON: a table of nodes, each a point with its success and failure child.

Equal subtrees are one node, so the table stays small where the tree it stands for is large:

.. code-block:: json

    {"root": 0,
     "nodes": [{"node": 0, "point": 0, "success": 1, "failure": null},
               {"node": 1, "point": 503, "success": 2, "failure": 3}, ...]}

``success`` is the only child of a reliable point; ``failure`` (null: the flight gives up
there) is the child after a failed correction at an unreliable one; B has neither.

Examples
--------
>>> from uavplan.policy import PolicyNode
>>> from uavplan.formats.policies import policy_from_dict, policy_to_dict
>>> b = PolicyNode(3)
>>> table = policy_to_dict(PolicyNode(0, PolicyNode(1, b, PolicyNode(2, b))))
>>> table["nodes"][1]
{'node': 1, 'point': 1, 'success': 2, 'failure': 3}
>>> policy_from_dict(table).success.failure.point
2
"""

from __future__ import annotations

from typing import Any

from ..errors import InstanceError
from ..policy import PolicyNode

__all__ = ["policy_to_dict", "policy_from_dict", "MAX_POLICY_NODES"]

#: The most nodes a policy file may hold.
MAX_POLICY_NODES = 2_000_000


def policy_to_dict(root: PolicyNode) -> dict[str, Any]:
    """The node table of a policy (nodes numbered from the root, depth first)."""
    number: dict[int, int] = {}
    nodes: list[PolicyNode] = []
    stack = [root]
    while stack:
        node = stack.pop()
        if id(node) in number:
            continue
        number[id(node)] = len(nodes)
        nodes.append(node)
        stack.extend(child for child in (node.failure, node.success) if child is not None)
    return {"root": 0, "nodes": [
        {"node": number[id(node)], "point": node.point,
         "success": number[id(node.success)] if node.success is not None else None,
         "failure": number[id(node.failure)] if node.failure is not None else None} for node in nodes]}


def _integer(value, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise InstanceError(f"{where}: {value!r} is not an integer")
    return value


def policy_from_dict(data: Any, where: str = "policy") -> PolicyNode:
    """The policy of a node table (as :func:`policy_to_dict` writes it).

    Raises
    ------
    InstanceError
        Not a node table: a missing or repeated node number, a child that is not in the
        table, a cycle, or more than :data:`MAX_POLICY_NODES` nodes. (Whether the points
        exist and the tree has a policy's shape is checked against the field by
        :func:`uavplan.policy.evaluate_policy`.)
    """
    if not isinstance(data, dict) or not isinstance(data.get("nodes"), list):
        raise InstanceError(f"{where}: not a policy (no 'nodes' list; write one with solve --objective adaptive --json)")
    rows = data["nodes"]
    if not rows or len(rows) > MAX_POLICY_NODES:
        raise InstanceError(f"{where}: a policy has 1 to {MAX_POLICY_NODES:,} nodes, this one {len(rows):,}")
    table: dict[int, dict] = {}
    for position, row in enumerate(rows, start=1):
        if not isinstance(row, dict):
            raise InstanceError(f"{where}: node entry {position} is not an object")
        number = _integer(row.get("node"), f"{where}: node entry {position}, 'node'")
        if number in table:
            raise InstanceError(f"{where}: node {number} appears twice")
        _integer(row.get("point"), f"{where}: node {number}, 'point'")
        for key in ("success", "failure"):
            if row.get(key) is not None:
                _integer(row[key], f"{where}: node {number}, '{key}'")
        table[number] = row
    root = _integer(data.get("root", 0), f"{where}: 'root'")
    if root not in table:
        raise InstanceError(f"{where}: the root node {root} is not in the table")
    built: dict[int, PolicyNode] = {}
    state: dict[int, int] = {}  # 1: on the path being built, 2: built
    stack = [(root, False)]
    while stack:
        number, ready = stack.pop()
        row = table[number]
        children = [row.get("success"), row.get("failure")]
        if ready:
            built[number] = PolicyNode(row["point"], *(built[child] if child is not None else None for child in children))
            state[number] = 2
            continue
        if state.get(number) == 2:
            continue
        state[number] = 1
        stack.append((number, True))
        for child in children:
            if child is None:
                continue
            if child not in table:
                raise InstanceError(f"{where}: node {number} points to node {child}, which is not in the table")
            if state.get(child) == 1:
                raise InstanceError(f"{where}: node {child} is its own descendant (a policy has no cycles)")
            if state.get(child) is None:
                stack.append((child, False))
    return built[root]
