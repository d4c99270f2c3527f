"""A population as one record of parallel arrays (no Python object per individual)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Population"]


@dataclass
class Population:
    """Individuals as rows: ``genes`` (one 0-1 gene per point), and per row the ``fitness``
    the selection reads, the flown ``lengths``, whether every check passes when every
    correction succeeds (``feasible``) and the success ``probabilities``."""

    genes: np.ndarray
    fitness: np.ndarray
    lengths: np.ndarray
    feasible: np.ndarray
    probabilities: np.ndarray

    def __len__(self) -> int:
        return self.genes.shape[0]

    def rows(self, keep: np.ndarray) -> Population:
        """The individuals ``keep`` (row numbers, in that order)."""
        return Population(self.genes[keep], self.fitness[keep], self.lengths[keep], self.feasible[keep],
                          self.probabilities[keep])

    def joined(self, other: Population) -> Population:
        """This population's rows, then ``other``'s."""
        return Population(*(np.concatenate([mine, theirs]) if mine.ndim == 1 else np.vstack([mine, theirs])
                            for mine, theirs in zip(self._columns(), other._columns())))

    def rescore(self, index: int, scored: Population) -> None:
        """Row ``index`` takes the scores of the one-row population ``scored``."""
        self.fitness[index] = scored.fitness[0]
        self.lengths[index] = scored.lengths[0]
        self.feasible[index] = scored.feasible[0]
        self.probabilities[index] = scored.probabilities[0]

    def _columns(self) -> tuple[np.ndarray, ...]:
        return self.genes, self.fitness, self.lengths, self.feasible, self.probabilities
