"""Shapes of the arrays the API takes: joint vectors of `dof` values, one or many."""

import numpy as np

from .errors import invalid


def joint_rows(value, dof: int, name: str) -> "tuple[np.ndarray, bool]":
    """`value` as a C-contiguous float64 array of shape (n, dof), and whether it was a
    single vector of shape (dof,)."""
    array = np.ascontiguousarray(value, dtype=np.float64)
    single = array.ndim == 1
    rows = array.reshape(1, -1) if single else array
    if rows.ndim != 2 or rows.shape[1] != dof:
        raise invalid(f"{name} has shape {array.shape}; expected ({dof},) or (n, {dof})")
    return rows, single


def joint_vector(value, dof: int, name: str) -> np.ndarray:
    """A limit or state given as a scalar (every joint) or `dof` values, as a C-contiguous
    float64 array of shape (dof,)."""
    array = np.asarray(value, dtype=np.float64)
    if array.ndim == 0:
        return np.full(dof, float(array))
    if array.shape != (dof,):
        raise invalid(f"{name} has shape {array.shape}; expected a scalar or ({dof},)")
    return np.ascontiguousarray(array)
