"""The neighbourhoods of the variable neighbourhood search, registered once.

Every neighbourhood is a *block move*: it removes ``removed`` consecutive points of the route
and puts in their place the best block of ``inserted`` points that keeps the projection order
(``inserted`` 0: a plain deletion). The paper's six are N1-N6; N7-N9 (gavns+) add a point,
the move the paper's set lacks. A new block neighbourhood is one entry in
:data:`NEIGHBOURHOODS`; the VNS kernel (:mod:`.vns`) runs any list of them in order.

Examples
--------
>>> from uavplan.solvers.heuristics.neighbourhoods import NEIGHBOURHOODS, PAPER, shapes
>>> NEIGHBOURHOODS["N2"].description
'replace 2 consecutive points by the best 2'
>>> shapes(PAPER).tolist()
[[1, 1], [2, 2], [3, 3], [1, 0], [2, 0], [3, 0]]
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ...errors import known

__all__ = ["Neighbourhood", "NEIGHBOURHOODS", "PAPER", "GROWING", "MAX_INSERTED", "shapes", "neighbourhood_names"]

#: The most points a block move inserts (the block search's depth).
MAX_INSERTED = 4


@dataclass(frozen=True)
class Neighbourhood:
    """A block move: ``removed`` consecutive points out, the best ``inserted`` points in."""

    name: str
    removed: int
    inserted: int
    in_paper: bool

    @property
    def description(self) -> str:
        if self.inserted == 0:
            return f"delete {self.removed} consecutive point" + ("s" if self.removed > 1 else "")
        more = "" if self.inserted == self.removed else " (one more)"
        return (f"replace {self.removed} consecutive point" + ("s" if self.removed > 1 else "")
                + f" by the best {self.inserted}{more}")


NEIGHBOURHOODS: dict[str, Neighbourhood] = {item.name: item for item in (
    Neighbourhood("N1", 1, 1, True),
    Neighbourhood("N2", 2, 2, True),
    Neighbourhood("N3", 3, 3, True),
    Neighbourhood("N4", 1, 0, True),
    Neighbourhood("N5", 2, 0, True),
    Neighbourhood("N6", 3, 0, True),
    Neighbourhood("N7", 1, 2, False),
    Neighbourhood("N8", 2, 3, False),
    Neighbourhood("N9", 3, 4, False),
)}

#: The paper's Algorithm 2 neighbourhoods, in its order.
PAPER = ("N1", "N2", "N3", "N4", "N5", "N6")
#: gavns+'s growing blocks.
GROWING = ("N7", "N8", "N9")


def shapes(names: Sequence[str]) -> np.ndarray:
    """The ``(removed, inserted)`` rows the VNS kernel takes, in order.

    Raises
    ------
    ConfigError
        For an unknown name.
    """
    rows = []
    for name in names:
        item = known(NEIGHBOURHOODS, name, "neighbourhood")
        rows.append((item.removed, item.inserted))
    return np.array(rows, dtype=np.int64).reshape(-1, 2)


def neighbourhood_names(config) -> tuple[str, ...]:
    """The neighbourhoods a :class:`~uavplan.config.GAVNSConfig` asks for: its
    ``neighbourhoods`` setting, else the paper's six (GAVNS), with the growing blocks for
    gavns+."""
    if config.neighbourhoods is not None:
        return tuple(config.neighbourhoods)
    return PAPER + GROWING if config.growing_blocks else PAPER
