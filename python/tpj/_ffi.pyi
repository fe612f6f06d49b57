# The out-of-line cffi module generated from include/tpj.h at build time.
from typing import Any

ffi: Any
