"""uavplan's speed and quality benchmarks (``python -m benchmarks --help``).

Benchmarks report times and ratios; they assert nothing. Data from ``../shared/data`` is
found from the repository root or ``$UAVPLAN_DATA``.
"""
