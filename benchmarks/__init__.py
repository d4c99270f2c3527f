"""uavplan's speed and quality benchmarks (``python -m benchmarks --help``).

Benchmarks report times and ratios; they assert nothing. The official datasets come from the
installed package.
"""
