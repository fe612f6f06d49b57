"""Build of the tpj Python package: libtpj.so and a cffi description of tpj.h.

`pip install ./python` runs `cargo build --release --locked -p tpj --lib` in the
repository this directory belongs to and puts the library into the package, next to
`_ffi.py`, the out-of-line cffi module made from `include/tpj.h` (the declarations the
compiler sees, so every struct layout is the C compiler's). `TPJ_LIBRARY=/path/libtpj.so`
uses a library already built instead (it must come from the same commit as the header).
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from setuptools import Distribution, setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent.parent
HEADER = ROOT / "include" / "tpj.h"


def cargo_library() -> Path:
    """libtpj.so of this checkout, built in release mode (a no-op when it is current)."""
    env_library = os.environ.get("TPJ_LIBRARY")
    if env_library:
        return Path(env_library)
    manifest = str(ROOT / "Cargo.toml")
    subprocess.run(
        ["cargo", "build", "--release", "--locked", "-p", "tpj", "--lib", "--manifest-path", manifest],
        check=True,
    )
    metadata = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps", "--manifest-path", manifest],
        check=True,
        capture_output=True,
        text=True,
    )
    return Path(json.loads(metadata.stdout)["target_directory"]) / "release" / "libtpj.so"


def declarations(header: Path) -> str:
    """tpj.h as cffi's cdef takes it: preprocessed by the C compiler (comments, guards and
    the C++ block gone, array sizes expanded), with its integer #defines appended."""
    cc = os.environ.get("CC", "cc")
    with tempfile.TemporaryDirectory() as stubs:
        # cffi knows size_t and the fixed-width integers itself.
        for name in ("stddef.h", "stdint.h"):
            Path(stubs, name).write_text("")
        args = [cc, "-E", "-P", "-nostdinc", "-I", stubs, str(header)]
        body = subprocess.run(args, check=True, capture_output=True, text=True).stdout
        macros = subprocess.run(args[:2] + ["-dM"] + args[2:], check=True, capture_output=True, text=True).stdout
    defines = []
    for line in macros.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1].startswith("TPJ_") and parts[2].isdigit():
            defines.append(f"#define {parts[1]} {parts[2]}")
    return body + "\n" + "\n".join(sorted(defines)) + "\n"


class BuildWithNative(build_py):
    """build_py, then libtpj.so and tpj/_ffi.py into the build tree."""

    def run(self) -> None:
        super().run()
        import cffi

        package = Path(self.build_lib) / "tpj"
        package.mkdir(parents=True, exist_ok=True)
        shutil.copy2(cargo_library(), package / "libtpj.so")
        ffi = cffi.FFI()
        ffi.cdef(declarations(HEADER))
        ffi.set_source("tpj._ffi", None)
        ffi.emit_python_code(str(package / "_ffi.py"))


class NativeDistribution(Distribution):
    """The package carries a native library: the wheel is platform-specific."""

    def has_ext_modules(self) -> bool:
        return True


if not HEADER.is_file():
    sys.exit(f"tpj's Python package builds inside the tpj repository: {HEADER} is missing")

setup(cmdclass={"build_py": BuildWithNative}, distclass=NativeDistribution)
