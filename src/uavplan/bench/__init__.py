"""uavplan's speed and quality benchmarks (``uavplan bench --help``).

Benchmarks report times and ratios; they assert nothing. The official datasets come from the
installed package.
"""

#: The suites (``uavplan bench SUITE``), each with what it measures.
SUITES = {
    "core": "exact solver speed on the competition datasets and CLI wall time",
    "ga": "GA, GAVNS and gavns+ over 30 seeds with the paper's parameters",
    "paper": "the paper's experiment under every reading its text allows (ablation over 30 seeds)",
    "scale": "exact and GAVNS on dense and long generated fields of 1k-100k points: time, memory, labels",
    "unreliable": "robust exact planning and the exact probability/length front on both datasets",
    "adaptive": "the exact optimal adaptive policy on both datasets, without and with revisits",
    "startup": "cold (fresh cache folder) and warm command-line runs, each a separate process paired with "
               "python -c 'import numpy'",
    "margin": "what a tracking margin (legs flown up to M m longer) costs in length, both datasets, proven",
    "limits": "the core cases solved within 10-degree climb and descent limits against without, side by side",
}
