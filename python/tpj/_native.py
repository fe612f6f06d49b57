"""The loaded libtpj.so and its declarations, and the check that turns a TpjStatus into
an exception."""

from pathlib import Path

from ._ffi import ffi
from .errors import error_for

lib = ffi.dlopen(str(Path(__file__).with_name("libtpj.so")))

_header_version = (lib.TPJ_VERSION_MAJOR << 16) | (lib.TPJ_VERSION_MINOR << 8) | lib.TPJ_VERSION_PATCH
if lib.tpj_version() >> 8 != _header_version >> 8:
    raise ImportError(
        f"tpj: libtpj.so is version {ffi.string(lib.tpj_version_string()).decode()}, "
        f"the package was built for {lib.TPJ_VERSION_MAJOR}.{lib.TPJ_VERSION_MINOR}"
    )


def last_error() -> str:
    """The calling thread's last error message of libtpj."""
    length = lib.tpj_last_error(ffi.NULL, 0)
    buffer = ffi.new("char[]", length + 1)
    lib.tpj_last_error(buffer, length + 1)
    return ffi.string(buffer).decode("utf-8", "replace")


def check(status: int) -> int:
    """`status` when it is a success (TPJ_OK or TPJ_CLAMPED), else raises its exception
    with the message libtpj left for this thread."""
    if status in (lib.TPJ_OK, lib.TPJ_CLAMPED):
        return status
    name = ffi.string(lib.tpj_status_name(status)).decode()
    raise error_for(status, name, last_error())


def doubles(array) -> "ffi.CData":
    """A `const double *` view of a C-contiguous float64 numpy array (no copy); the array
    must outlive the call."""
    return ffi.from_buffer("double[]", array)
