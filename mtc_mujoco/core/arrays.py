"""Type aliases of the numeric code (for the type checker; nothing here runs any computation)."""

from __future__ import annotations

from typing import TypeAlias

import numpy as np

# What the laws, curves and geometry return for an argument that may be one value or an array of
# samples: a float (a numpy scalar) for a scalar argument, an array for an array argument.
Real: TypeAlias = float | np.ndarray
