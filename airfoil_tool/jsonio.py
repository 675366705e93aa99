"""JSON text of the toolkit's results: NaN and inf as ``null``, numpy values as Python numbers.

Used by the library when it writes a JSON file (``airfoil design``) and by the CLI's ``--json``.
Light at import time (numpy is imported only when a value needs it).
"""

from __future__ import annotations

import json
import math
from typing import Any


def jsonable(o: Any) -> Any:
    """``o`` with numpy scalars/arrays as Python numbers/lists, non-finite floats as None and
    path-like objects as strings (dict keys become strings)."""
    try:
        import numpy as np

        if isinstance(o, np.generic):
            o = o.item()
        elif isinstance(o, np.ndarray):
            return [jsonable(x) for x in o.tolist()]
    except ImportError:  # pragma: no cover
        pass
    if isinstance(o, float):
        return o if math.isfinite(o) else None
    if isinstance(o, dict):
        return {str(k): jsonable(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [jsonable(v) for v in o]
    if hasattr(o, "__fspath__"):
        return str(o)
    return o


def dumps_json(obj: Any) -> str:
    """Indented JSON text of ``obj`` (see :func:`jsonable`); never emits NaN or Infinity."""
    return json.dumps(jsonable(obj), indent=2, allow_nan=False)
