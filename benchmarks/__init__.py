"""``python -m benchmarks`` in a checkout: the benchmarks of the installed package
(:mod:`uavplan.bench`, also ``uavplan bench``). They report times and ratios; they assert
nothing."""
