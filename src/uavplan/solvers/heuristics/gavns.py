"""GAVNS, the paper's genetic algorithm with variable neighbourhood search, and gavns+.

The faithful algorithm (:func:`solve_gavns`) follows the paper's section 3 as settled in
:mod:`.construction`, :mod:`.operators` and :mod:`.vns`. The improved variant
(:func:`solve_gavns_plus`) adds what measurement showed pays (benchmarks/ga.py); the faithful
one stays unchanged.
"""

from __future__ import annotations

import numpy as np

from ...config import GAVNS_PLUS_DEFAULTS, GAVNSConfig
from ...instance import Instance
from ..result import Result
from .ga import ProgressCallback, evolve

__all__ = ["solve_gavns", "solve_gavns_plus", "PLUS_DEFAULTS"]


def solve_gavns(instance: Instance, config: GAVNSConfig | None = None, rng: np.random.Generator | None = None,
                progress: ProgressCallback | None = None) -> Result:
    """GAVNS as the paper describes it.

    Parameters
    ----------
    instance : Instance
        Straight or turn-aware (the paper uses R = 200 m).
    config : GAVNSConfig, optional
        Paper defaults: population 100, pool 100, 500 generations, Pc 0.8, Pm 0.25, VNS on.
    rng : numpy.random.Generator, optional
        Every random choice of the run; the same seed gives the same result bit for bit.

    Returns
    -------
    Result
        The best feasible route found, ``optimal`` None, ``history`` per generation and
        ``stats["best_generation"]``, the generation the best was first reached.

    Notes
    -----
    Each open point of the paper's text is a setting; the defaults are the readings closest
    to the paper's reported behaviour, measured in ``docs/paper-reading.md``.

    1. *Encoding.* A 0-1 gene per point (A and B fixed to 1), genes in projection order (the
       order the route visits them); the route visits the chosen correction points ordered by
       their projection on AB.
    2. *Initialisation* (Eqs. 21-26). From A: the next type is the one whose error has the
       smaller margin; the candidates are the points of that type in the sphere the errors
       still allow, ahead along AB, passing the turning-radius filter; one is drawn with
       probability proportional to its projection on AB; stop when B is reachable. An
       individual meeting a dead end is drawn again (the section's "initial feasible
       solutions").
    3. *Selection, crossover.* Linear-rank selection of ``pool_size`` parents; pairs exchange
       tails after a random cut with probability Pc.
    4. *Reselected mutation* (Table 1) with probability Pm: a point of the route is replaced
       by another candidate of its type from the same hemisphere (the count of chosen points
       of that type is kept), else the common mutation flips it.
    5. *Evaluation*: ``f = length + M`` for infeasible individuals.
    6. *Replacement with elitism*: children plus the two best parents, the best N survive.
    7. *VNS* (Algorithm 2, read literally) on each generation's best individual: in N_k one
       random feasible neighbour is drawn (N1-N3 replace 1-3 consecutive points by random
       ones keeping the projection order, N4-N6 delete 1-3 consecutive points); a better one
       is taken and the search goes back to N1, else on to N_k+1, until N6 fails.
       ``vns_moves="best-block"`` enumerates instead (uavplan 0.1.0: the best block at the first
       improving position), which converges at generation 1.
    """
    config = config or GAVNSConfig()
    rng = rng if rng is not None else np.random.default_rng()
    return evolve(instance, config, rng, reselect=True, vns=config.vns, algorithm="gavns", progress=progress)


#: What gavns+ changes from GAVNS by default, each measured in benchmarks/ga.py.
PLUS_DEFAULTS = GAVNS_PLUS_DEFAULTS


def solve_gavns_plus(instance: Instance, config: GAVNSConfig | None = None, rng: np.random.Generator | None = None,
                     progress: ProgressCallback | None = None, exact=None) -> Result:
    """gavns+: GAVNS with measured changes (and optional extras).

    Notes
    -----
    The paper's VNS can only replace or delete points, and it runs on the best individual
    only, so once that individual is a local optimum no child can displace it (a child would
    have to beat a searched route unsearched) and the run stalls at generation 1. gavns+
    searches with the enumerating VNS (``vns_moves="best-block"``) and changes (``PLUS_DEFAULTS``):

    - ``vns_individuals=10``: each generation the VNS runs on the 10 best *distinct*
      individuals not searched before (a memetic GA; searched genomes are remembered, VNS is
      deterministic), so the population holds local optima of several basins;
    - ``growing_blocks=True``: neighbourhoods N7-N9 replace 1-3 consecutive points by the best
      block of one point more, the only move that can add a correction point;
    - ``construction_backtracks=1000``: the construction steps back at a dead end.

    Left off by default: ``exact_local_search`` (the exact solver on the corridor of
    ``local_search_radius`` metres around the best route). Everything else is GAVNS. The
    exact solver, ``exact(instance, config) -> Result``, is handed in by the registry (a
    method does not look other methods up).

    Raises
    ------
    ConfigError
        ``exact_local_search`` without an exact solver handed in (call it through
        :func:`uavplan.solve`).
    """
    from ...errors import ConfigError
    from .local_search import CorridorSearch

    config = config if config is not None else GAVNSConfig(**PLUS_DEFAULTS)
    rng = rng if rng is not None else np.random.default_rng()
    if config.exact_local_search and exact is None:
        raise ConfigError("exact_local_search runs the exact solver: call gavns+ through uavplan.solve")
    local_search = CorridorSearch(instance, config.local_search_radius, exact) if config.exact_local_search else None
    return evolve(instance, config, rng, reselect=True, vns=config.vns, algorithm="gavns+",
                  local_search=local_search, progress=progress)
