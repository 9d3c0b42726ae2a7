"""Best-of CPU timings with the timed functions alternating: what every ratio of `bench` is made
of, so that a shared machine's other work falls on none of the functions compared."""

from __future__ import annotations

import time
from collections.abc import Callable


def best_interleaved(repeats: int, *functions: Callable[[], object]) -> list[float]:
    """Best CPU time of each function, the functions alternating: a few ms each, so a shared
    machine's other work (which wall time would count) falls on none of them."""
    best = [float("inf")] * len(functions)
    for _ in range(repeats):
        for i, fn in enumerate(functions):
            start = time.process_time()
            fn()
            best[i] = min(best[i], time.process_time() - start)
    return best
