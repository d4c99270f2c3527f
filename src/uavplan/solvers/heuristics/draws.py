"""The run's generator handed to the compiled core.

The core draws from the caller's :class:`numpy.random.Generator` through numpy's BitGenerator
C interface (its ``capsule``), with numpy's own algorithms for ``random()`` and
``integers(0, k)``: one seed gives one stream across Python and the core. While the core
draws, the bit generator's lock is held, as numpy's own methods hold it.

Examples
--------
>>> import numpy as np
>>> rng = np.random.default_rng(1)
>>> with drawing_from(rng) as bit_generator:
...     type(bit_generator).__name__
'PCG64'
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator

import numpy as np

__all__ = ["drawing_from"]


@contextmanager
def drawing_from(rng: np.random.Generator) -> Iterator[np.random.BitGenerator]:
    """``rng``'s bit generator, its lock held for the duration."""
    bit_generator = rng.bit_generator
    with bit_generator.lock:
        yield bit_generator
