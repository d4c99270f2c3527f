"""Metaheuristics: the paper's GAVNS and plain GA, and gavns+.

==================  =========================================================================
module              what it holds
==================  =========================================================================
``encoding``        chromosome, decoding, the evaluation every objective shares
``construction``    the space-vector projection heuristic (initial population)
``operators``       selection, crossover, the reselected and the common mutation
``neighbourhoods``  the VNS neighbourhoods, registered once
``vns``             the one variable neighbourhood search kernel
``ga``              the generational loop and the plain GA
``gavns``           GAVNS and gavns+
``local_search``    gavns+'s optional exact corridor search
==================  =========================================================================
"""

from __future__ import annotations

__all__ = ["solve_ga", "solve_gavns", "solve_gavns_plus", "PLUS_DEFAULTS"]

def __getattr__(name: str):
    # The methods load on first use; the neighbourhood table is importable without numpy's
    # arrays of the run.
    if name == "solve_ga":
        from .ga import solve_ga

        return solve_ga
    if name in ("solve_gavns", "solve_gavns_plus", "PLUS_DEFAULTS"):
        from . import gavns

        return getattr(gavns, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
