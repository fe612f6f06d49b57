"""Exceptions of tpj: one per TpjStatus error, each carrying the status and libtpj's
message (which names the argument, joint, grid point or limit)."""


class TpjError(Exception):
    """A libtpj call failed.

    Attributes:
        status: the TpjStatus value (int), e.g. 8.
        status_name: its name, e.g. ``"TPJ_ERR_INFEASIBLE"``.
        message: libtpj's message.
    """

    def __init__(self, status: int, status_name: str, message: str) -> None:
        super().__init__(f"{status_name}: {message}")
        self.status = status
        self.status_name = status_name
        self.message = message


class InvalidArgumentError(TpjError, ValueError):
    """An argument is malformed: wrong shape, NaN or inf, a non-positive limit, ..."""


class UrdfError(TpjError, ValueError):
    """The URDF is malformed or describes no usable serial chain."""


class UnknownLinkError(TpjError, ValueError):
    """A base or tip link that the URDF does not contain."""


class PathError(TpjError, ValueError):
    """The path is malformed (repeated waypoints, a corner, leaves the joint range, ...)."""


class InfeasibleError(TpjError):
    """No trajectory satisfies the limits; the message names the grid point and joint."""


class UnsupportedError(TpjError):
    """The request is valid but this build does not support it."""


class SolverError(TpjError):
    """A numerical solver inside tpj failed."""


class TpjIOError(TpjError, OSError):
    """A file could not be read."""


_BY_STATUS = {
    "TPJ_ERR_INVALID_ARGUMENT": InvalidArgumentError,
    "TPJ_ERR_NULL_POINTER": InvalidArgumentError,
    "TPJ_ERR_URDF": UrdfError,
    "TPJ_ERR_UNKNOWN_LINK": UnknownLinkError,
    "TPJ_ERR_PATH": PathError,
    "TPJ_ERR_INFEASIBLE": InfeasibleError,
    "TPJ_ERR_UNSUPPORTED": UnsupportedError,
    "TPJ_ERR_SOLVER": SolverError,
    "TPJ_ERR_IO": TpjIOError,
}


def error_for(status: int, status_name: str, message: str) -> TpjError:
    """The exception of a failed call."""
    return _BY_STATUS.get(status_name, TpjError)(status, status_name, message)


def invalid(message: str) -> InvalidArgumentError:
    """The error of a bad argument found before libtpj is called (a wrong array shape)."""
    return InvalidArgumentError(3, "TPJ_ERR_INVALID_ARGUMENT", message)
