"""What planning from Python costs over the same plan through the C ABI, in one run:
a C program (plan_loop.c, compiled here against the package's own libtpj.so and the checkout's
tpj.h)
and `tpj.plan` plan the shipped 6-axis arm along the shipped Fig. 6-like waypoints,
`--repeats` times per round, each round a fresh process of each side, interleaved; the
median plan of each round, and the best and the median round (a process's memory layout
moves its speed by up to 1.6x from one start to the next, so both sides start alike).

    python python/bench/plan_overhead.py [--repeats 30] [--rounds 9]
"""

import argparse
import datetime
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import tpj

HERE = Path(__file__).resolve().parent
ROBOTS = HERE.parents[1] / "robots"
URDF = ROBOTS / "industrial6.urdf"
WAYPOINTS = ROBOTS / "paths" / "industrial6_fig6.csv"
JERK_MAX = 250.0


def compile_loop(directory: Path) -> Path:
    package = Path(tpj.__file__).parent
    binary = directory / "plan_loop"
    # The library's SONAME is libtpj.so.<major>: the loader looks for that name.
    soname = subprocess.run(
        ["objdump", "-p", str(package / "libtpj.so")], check=True, capture_output=True, text=True
    ).stdout.split("SONAME")[1].split()[0]
    (directory / soname).symlink_to(package / "libtpj.so")
    subprocess.run(
        [
            os.environ.get("CC", "cc"),
            "-O2",
            "-I",
            str(HERE.parents[1] / "include"),
            str(HERE / "plan_loop.c"),
            "-o",
            str(binary),
            str(package / "libtpj.so"),
            f"-Wl,-rpath,{directory}",
        ],
        check=True,
    )
    return binary


def python_median(method: str, repeats: int) -> float:
    """The median time of `tpj.plan` over `repeats` plans, s (run in a fresh process by
    `main`, as the C loop is)."""
    robot = tpj.Robot.from_urdf(URDF)
    path = tpj.Path.from_waypoints(np.loadtxt(WAYPOINTS, delimiter=",", skiprows=1, ndmin=2))
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        tpj.plan(robot, path, method, jerk_max=JERK_MAX)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--python-loop", nargs=2, metavar=("METHOD", "REPEATS"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.python_loop:
        print(python_median(args.python_loop[0], int(args.python_loop[1])))
        return
    waypoints = np.loadtxt(WAYPOINTS, delimiter=",", skiprows=1, ndmin=2)
    with tempfile.TemporaryDirectory() as scratch:
        csv = Path(scratch) / "waypoints.csv"
        np.savetxt(csv, waypoints, delimiter=",", fmt="%.17g")
        loop = compile_loop(Path(scratch))
        print(
            f"# plan_overhead, {datetime.date.today()}, {platform.machine()}, {os.cpu_count()} cores, "
            f"Python {platform.python_version()}, tpj {tpj.__version__}; {args.rounds} rounds of "
            f"{args.repeats} plans, each round a fresh process per side"
        )
        print("| method | C ABI, ms (best round / median round) | Python, ms (best / median) | Python / C (best, median) |")
        print("|---|---:|---:|---:|")
        for method in ("torque", "jerk"):
            c_rounds, py_rounds = [], []
            for _ in range(args.rounds):
                c_command = [str(loop), str(URDF), str(csv), str(tpj.METHODS[method]), str(JERK_MAX), str(args.repeats)]
                py_command = [sys.executable, __file__, "--python-loop", method, str(args.repeats)]
                c_rounds.append(float(subprocess.run(c_command, check=True, capture_output=True, text=True).stdout))
                py_rounds.append(float(subprocess.run(py_command, check=True, capture_output=True, text=True).stdout))
            c_best, py_best = min(c_rounds), min(py_rounds)
            c_median, py_median = statistics.median(c_rounds), statistics.median(py_rounds)
            print(
                f"| {method} | {1e3 * c_best:.3f} / {1e3 * c_median:.3f} | {1e3 * py_best:.3f} / "
                f"{1e3 * py_median:.3f} | {py_best / c_best:.3f}, {py_median / c_median:.3f} |"
            )


if __name__ == "__main__":
    main()
