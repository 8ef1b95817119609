"""Wall time of one simulated run of the thesis path, per method (median of repeats).

.venv/bin/python benchmarks/bench_simulation.py [--repeats 30]
"""

from __future__ import annotations

import argparse
import statistics
import time

from rlsdrive.run.simulate import simulate
from rlsdrive.sim.models import get_surface


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    args = parser.parse_args()
    for method in ("open-loop", "feedback", "rls"):
        times = []
        for seed in range(args.repeats):
            start = time.perf_counter()
            record, robot = simulate(method, get_surface("cement"), seed)
            times.append(time.perf_counter() - start)
        steps = len(robot.plant.times)
        print(
            f"{method:9s} median {statistics.median(times) * 1e3:6.1f} ms per run "
            f"({steps} plant steps, {record.segments[-1].t_end:.1f} s simulated)"
        )


if __name__ == "__main__":
    main()
