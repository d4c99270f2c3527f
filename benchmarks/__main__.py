"""``python -m benchmarks [SUITE ...] [--out DIR]``: the same as ``uavplan bench``."""

from uavplan.bench.__main__ import main

raise SystemExit(main())
