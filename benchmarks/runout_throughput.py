"""Throughput (particle-steps per second) at 1 and 2 threads, cost against particle count,
and memory for a million particles, on AvaFrame's dam-break case (22/21 deg).

    PYTHONPATH=src python benchmarks/runout_throughput.py
Writes benchmarks/results/runout_throughput.csv / .md. Runs each configuration in a fresh
process (numba's thread count is fixed per process) and reads its peak RSS.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
CHILD = r'''
import json, resource, sys, time
sys.path.insert(0, sys.argv[4])
from dfpipe.runtime import set_threads
threads = set_threads(int(sys.argv[1]))
from runout_avaframe_case import terrain, DELTA
from runout_common import dambreak_scene
from dfpipe.runout import dispatch, simulate
dispatch.PARALLEL_MIN = 1 if threads > 1 else 10**12
sp, t_end = float(sys.argv[2]), float(sys.argv[3])
simulate(terrain(2.0), dambreak_scene(DELTA, 3.0, 0.2, 0.2))  # compile
scene = dambreak_scene(DELTA, sp, t_end, t_end)
res = simulate(terrain(max(sp, 0.5)), scene)
info = res.info
n, steps, wall = info["particles_initial"], info["steps"], info["wall_time"]
print(json.dumps({"threads": threads, "spacing_m": sp, "particles": n, "steps": steps, "wall_s": round(wall, 3),
                  "particle_steps_per_s": round(n * steps / wall),
                  "s_per_particle_step": wall / (n * steps),
                  "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)}))
'''


def run(threads, spacing, t_end):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE.parent / "src"), os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-c", CHILD, str(threads), str(spacing), str(t_end), str(HERE)],
                         capture_output=True, text=True, env=env, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main():
    sys.path.insert(0, str(HERE))
    from runout_common import write_tables

    rows = []
    for threads in (1, 2):
        for spacing, t_end in ((1.0, 1.0), (0.5, 0.5), (0.25, 0.1)):
            rows.append(run(threads, spacing, t_end))
            print(rows[-1], flush=True)
    rows.append(run(2, 0.14, 0.02))  # about a million particles: memory
    print(rows[-1], flush=True)
    write_tables("runout_throughput", rows,
                 "AvaFrame's dam-break case (22/21 deg) at several particle spacings, 1 and 2 threads (parallel "
                 "kernels forced on for 2 threads). wall_s covers the whole simulate call except compilation "
                 "(gridding of outputs included); peak_rss_mb is the process's peak resident memory.")


if __name__ == "__main__":
    main()
