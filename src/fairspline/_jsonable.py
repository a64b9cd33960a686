"""Plain-JSON values of report objects: the one converter every writer uses.

Internal to fairspline, shared by the CLI, the editor's API, the demo and the result records'
``to_dict``.  numpy scalars and arrays become Python numbers and lists, tuples become lists,
mapping keys become strings, and non-finite floats (NaN, ±inf) become ``None``, since JSON
has no spelling for them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["jsonable"]


def jsonable(value: Any) -> Any:
    """Plain-JSON copy of ``value``: NaN and infinities become None.

    Examples
    --------
    >>> import numpy as np
    >>> jsonable({"a": np.array([1.0, np.nan]), 2: (np.int64(3), float("inf"))})
    {'a': [1.0, None], '2': [3, None]}
    """
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        f = float(value)
        return f if math.isfinite(f) else None
    return value
