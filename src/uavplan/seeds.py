"""The one seed scheme of paired runs.

Run k of a set of paired runs (``uavplan compare``, a campaign, the GA benchmarks,
:func:`uavplan.experiments.compare.compare` given a count) draws from
``numpy.random.default_rng(seed_k)``, seed_k being ``SeedSequence(root).spawn(count)[k]`` as a
32-bit integer (:func:`uavplan.experiments.campaign.seed_values`). The root is
:data:`ROOT_SEED` unless one is given, everywhere, so the same command gives the same runs
wherever it is run from. A single ``uavplan solve --seed S`` run seeds its generator with S.
"""

__all__ = ["ROOT_SEED"]

#: The root seed of paired runs unless one is given (the paper's year, as the paper-dataset1
#: campaign has always had it).
ROOT_SEED = 2019
