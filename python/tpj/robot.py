"""`Robot`: a serial chain loaded from a URDF, with its limits and rigid-body dynamics."""

import os
from typing import NamedTuple, Optional, Union

import numpy as np

from ._arrays import joint_rows, joint_vector
from ._native import check, doubles, ffi, lib
from .errors import invalid


class Limits(NamedTuple):
    """The URDF limits of each joint, arrays of shape (dof,): position range (rad or m;
    -inf/+inf for continuous joints), velocity (rad/s), effort (N*m) and Coulomb friction
    (N*m). A limit the URDF does not give is +inf."""

    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    effort: np.ndarray
    friction: np.ndarray


def _text(getter, *args) -> str:
    """A string from one of libtpj's name getters (length query, then copy)."""
    length = ffi.new("size_t *")
    check(getter(*args, ffi.NULL, 0, length))
    buffer = ffi.new("char[]", length[0] + 1)
    check(getter(*args, buffer, length[0] + 1, ffi.NULL))
    return ffi.string(buffer).decode()


def _optional(name: Optional[str]):
    return ffi.NULL if name is None else ffi.new("char[]", name.encode())


class Robot:
    """A serial chain from `base` to `tip` of a URDF (tpj_robot_load_urdf).

    Links on fixed joints are lumped into the moving body they hang from; side branches
    (gripper fingers) are locked (see `set_branch_position`). Joint arrays everywhere in
    the API are in the order of `joint_names`, base first.
    """

    def __init__(self, handle) -> None:
        self._handle = ffi.gc(handle, lib.tpj_robot_free)
        dof = ffi.new("size_t *")
        check(lib.tpj_robot_dof(self._handle, dof))
        self.dof: int = dof[0]

    @classmethod
    def from_urdf(
        cls,
        urdf: Union[str, bytes, os.PathLike],
        base: Optional[str] = None,
        tip: Optional[str] = None,
    ) -> "Robot":
        """Loads a URDF given as a file path or as its XML text (a string starting with
        ``<``, or bytes). `base` and `tip` name the chain's links (None: the root link
        and the single leaf link)."""
        out = ffi.new("TpjRobot **")
        if isinstance(urdf, bytes) or (isinstance(urdf, str) and urdf.lstrip().startswith("<")):
            xml = urdf if isinstance(urdf, bytes) else urdf.encode()
            check(lib.tpj_robot_parse_urdf(xml, len(xml), _optional(base), _optional(tip), out))
        else:
            path = os.fsencode(urdf)
            check(lib.tpj_robot_load_urdf(path, _optional(base), _optional(tip), out))
        return cls(out[0])

    @property
    def joint_names(self) -> "list[str]":
        """The URDF names of the moving joints, base first."""
        return [_text(lib.tpj_robot_joint_name, self._handle, i) for i in range(self.dof)]

    @property
    def base_link(self) -> str:
        """The chain's base link: the frame of gravity."""
        return _text(lib.tpj_robot_base_link, self._handle)

    @property
    def tip_link(self) -> str:
        """The chain's tip link: the frame of the payload."""
        return _text(lib.tpj_robot_tip_link, self._handle)

    @property
    def limits(self) -> Limits:
        """The URDF limits of each joint."""
        arrays = [np.empty(self.dof) for _ in range(5)]
        check(lib.tpj_robot_limits(self._handle, *(doubles(a) for a in arrays)))
        return Limits(*arrays)

    @property
    def branch_joints(self) -> "list[str]":
        """Moving joints off the chain (a gripper's fingers), locked and lumped."""
        count = ffi.new("size_t *")
        check(lib.tpj_robot_branch_count(self._handle, count))
        return [_text(lib.tpj_robot_branch_joint_name, self._handle, i) for i in range(count[0])]

    def branch_position(self, joint: str) -> float:
        """The position a side-branch joint is locked at, rad (m)."""
        position = ffi.new("double *")
        check(lib.tpj_robot_branch_position(self._handle, joint.encode(), position))
        return position[0]

    def set_branch_position(self, joint: str, position: float) -> None:
        """Locks side-branch joint `joint` at `position`, rad (m), within its URDF limits."""
        check(lib.tpj_robot_set_branch_position(self._handle, joint.encode(), float(position)))

    def set_gravity(self, gravity) -> None:
        """The gravity vector in the base frame, m/s^2 (default (0, 0, -9.81))."""
        g = joint_vector(gravity, 3, "gravity")
        check(lib.tpj_robot_set_gravity(self._handle, doubles(g)))

    def set_payload(self, mass: float, com=(0.0, 0.0, 0.0), inertia=(0.0,) * 6) -> None:
        """The payload of the tip link: `mass` kg, `com` (3) m in the tip frame, `inertia`
        (6: ixx, ixy, ixz, iyy, iyz, izz) kg*m^2 about the centre of mass. Mass 0 removes
        it."""
        c = joint_vector(com, 3, "com")
        i = joint_vector(inertia, 6, "inertia")
        check(lib.tpj_robot_set_payload(self._handle, float(mass), doubles(c), doubles(i)))

    def inverse_dynamics(self, q, qd, qdd) -> np.ndarray:
        """tau = M(q) qdd + C(q, qd) qd + g(q) + F sign(qd), N*m, by RNEA.

        Each argument has shape (dof,) for one state or (n, dof) for n states; the result
        has the same shape."""
        (qs, single), (qds, _), (qdds, _) = (
            joint_rows(v, self.dof, name) for v, name in ((q, "q"), (qd, "qd"), (qdd, "qdd"))
        )
        n = qs.shape[0]
        if qds.shape[0] != n or qdds.shape[0] != n:
            raise invalid(
                f"q, qd and qdd hold {n}, {qds.shape[0]} and {qdds.shape[0]} states; they must "
                "hold as many"
            )
        tau = np.empty((n, self.dof))
        for k in range(n):
            check(
                lib.tpj_robot_inverse_dynamics(
                    self._handle, doubles(qs[k]), doubles(qds[k]), doubles(qdds[k]), doubles(tau[k])
                )
            )
        return tau[0] if single else tau

    def mass_matrix(self, q) -> np.ndarray:
        """M(q), kg*m^2, by CRBA: shape (dof, dof) for q of shape (dof,), or (n, dof, dof)
        for (n, dof)."""
        qs, single = joint_rows(q, self.dof, "q")
        mass = np.empty((qs.shape[0], self.dof, self.dof))
        for k in range(qs.shape[0]):
            check(lib.tpj_robot_mass_matrix(self._handle, doubles(qs[k]), doubles(mass[k])))
        return mass[0] if single else mass

    def __repr__(self) -> str:
        return f"Robot({self.base_link!r} -> {self.tip_link!r}, {self.dof} joints)"
