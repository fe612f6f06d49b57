"""`Path`: the geometric path q(s) a trajectory follows."""

from typing import NamedTuple

import numpy as np

from ._native import check, doubles, ffi, lib
from .errors import invalid


class PathPoint(NamedTuple):
    """q(s) and its derivatives with respect to s: arrays of shape (dof,), or (n, dof)
    for n values of s."""

    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    dddq: np.ndarray


class Path:
    """A joint-space path q(s), s in `domain`."""

    def __init__(self, handle) -> None:
        self._handle = ffi.gc(handle, lib.tpj_path_free)
        dof = ffi.new("size_t *")
        check(lib.tpj_path_dof(self._handle, dof))
        self.dof: int = dof[0]

    @classmethod
    def from_waypoints(cls, waypoints) -> "Path":
        """tpj's quintic spline (C^4) through `waypoints` (n x dof, rad or m), at rest at
        both ends; s is the accumulated chord length in joint space
        (tpj_path_from_waypoints)."""
        w = np.ascontiguousarray(waypoints, dtype=np.float64)
        if w.ndim != 2:
            raise invalid(f"waypoints has shape {w.shape}; expected (n, dof)")
        out = ffi.new("TpjPath **")
        check(lib.tpj_path_from_waypoints(doubles(w), w.shape[0], w.shape[1], out))
        return cls(out[0])

    @classmethod
    def from_ppoly(cls, ppoly) -> "Path":
        """Exactly the piecewise polynomial `ppoly`: a scipy ``PPoly`` or ``CubicSpline``
        (or anything with its ``x`` breakpoints and ``c`` coefficients, shape
        (degree + 1, K) or (degree + 1, K, dof)), of degree at most 7 and C^2
        (tpj_path_from_ppoly). A scipy spline's ``bc_type`` (clamped, natural,
        not-a-knot) is in its coefficients already."""
        breaks = np.ascontiguousarray(ppoly.x, dtype=np.float64)
        coeffs = np.asarray(ppoly.c, dtype=np.float64)
        if coeffs.ndim == 2:
            coeffs = coeffs[:, :, None]
        if breaks.ndim != 1 or coeffs.ndim != 3 or coeffs.shape[1] != breaks.shape[0] - 1:
            raise invalid(
                f"ppoly has breakpoints of shape {breaks.shape} and coefficients of shape "
                f"{np.shape(ppoly.c)}; expected (K + 1,) and (degree + 1, K[, dof])"
            )
        coeffs = np.ascontiguousarray(coeffs)
        degree, dof = coeffs.shape[0] - 1, coeffs.shape[2]
        out = ffi.new("TpjPath **")
        check(lib.tpj_path_from_ppoly(doubles(breaks), breaks.shape[0], doubles(coeffs), degree, dof, out))
        return cls(out[0])

    @property
    def domain(self) -> "tuple[float, float]":
        """(s_start, s_end)."""
        start, end = ffi.new("double *"), ffi.new("double *")
        check(lib.tpj_path_domain(self._handle, start, end))
        return start[0], end[0]

    def eval(self, s) -> PathPoint:
        """q(s), q'(s), q''(s), q'''(s) at a scalar `s` (arrays (dof,)) or an array of s
        (arrays (n, dof)); s outside the domain is clamped to it."""
        points = np.atleast_1d(np.asarray(s, dtype=np.float64))
        out = [np.empty((points.shape[0], self.dof)) for _ in range(4)]
        for k, sk in enumerate(points):
            check(lib.tpj_path_eval(self._handle, float(sk), *(doubles(a[k]) for a in out)))
        return PathPoint(*(a[0] for a in out)) if np.ndim(s) == 0 else PathPoint(*out)

    def __repr__(self) -> str:
        start, end = self.domain
        return f"Path({self.dof} joints, s in [{start:g}, {end:g}])"
