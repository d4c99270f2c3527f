"""uavplan's speed and quality benchmarks (``uavplan bench --help``).

Benchmarks report times and ratios; they assert nothing. The official datasets come from the
installed package.
"""
