"""Writing study results: JSON encoding of numpy values."""
from __future__ import annotations

import numpy as np

__all__ = ["json_default"]


def json_default(obj):
    """``json.dumps(..., default=json_default)``: numpy arrays, scalars and booleans as JSON."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.bool_):
        return bool(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")
