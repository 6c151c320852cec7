"""plan.json validation, writing and reading at the largest route a plan may hold.

    .venv/bin/python benchmarks/planfile_speed.py [--waypoints N]

Builds a version-2 plan of N waypoints (default :data:`vastpath.planfile.MAX_WAYPOINTS`, with
lat/lon, ground and AGL, and a searched route of as many points) and prints the wall time of
validating it (``plan_file_of``), of dumping it to JSON-ready data (``PlanFile.to_json_dict``)
and of reading the written file back (``read_plan_file``: strict JSON, then validation), and
the file's size.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from vastpath.atomic import write_json
from vastpath.planfile import MAX_WAYPOINTS, plan_file_of, read_plan_file


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--waypoints", type=int, default=MAX_WAYPOINTS)
    n = parser.parse_args().waypoints
    wps = [{"x_km": i * 1e-3, "y_km": 0.5, "alt_m": 1000.0 + i % 7, "ground_m": 900.0,
            "agl_m": 100.0 + i % 7, "lat": 49.0, "lon": -123.0} for i in range(n)]  # fmt: skip
    data = {"format_version": 2, "status": "safe", "status_reason": "", "scenario": "s",
            "method": "two-layer", "seed": 0, "violations": [], "waypoints": wps,
            "searched_route": [[w["x_km"], w["y_km"], w["alt_m"]] for w in wps]}  # fmt: skip
    t0 = time.perf_counter()
    plan = plan_file_of(data)
    t1 = time.perf_counter()
    dumped = plan.to_json_dict()
    t2 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        path = write_json(Path(tmp) / "plan.json", dumped)
        size = path.stat().st_size
        t3 = time.perf_counter()
        read_plan_file(path)
        t4 = time.perf_counter()
    print(f"{n} waypoints: validate {t1 - t0:.3f} s, dump {t2 - t1:.3f} s, "
          f"read the file {t4 - t3:.3f} s ({size / 1e6:.1f} MB)")  # fmt: skip


if __name__ == "__main__":
    main()
