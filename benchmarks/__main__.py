"""``python -m benchmarks [SUITE ...] [--out DIR]``: the same as ``uavplan bench``.

``python -m benchmarks docs`` rewrites the timing tables of README.md and docs/*.md from the
runs stored in docs/bench (made with ``python -m benchmarks SUITE --out docs/bench``).
"""

import sys
from pathlib import Path

if sys.argv[1:2] == ["docs"]:
    from uavplan.bench.docs import rewrite

    for path in rewrite(Path(__file__).resolve().parent.parent):
        print(f"rewrote the tables of {path}")
    raise SystemExit(0)

from uavplan.bench.__main__ import main  # noqa: E402

raise SystemExit(main())
