"""One plan in this process, made through a C function nothing else here calls, so that
valgrind can count the machine instructions of that plan alone: a measure of a fresh
process's planning that a shared, loaded machine does not disturb (wall times there vary 2-5x).

    valgrind --tool=callgrind --callgrind-out-file=cg.out --collect-atstart=no \
        --toggle-collect=methodcaller_call python tools/plan_instructions.py TASK
    grep Collected   # in valgrind's output: the instructions of `plan(TASK)`

With the disk cache warm (plan TASK once before, same VFTWIN_CACHE_DIR and code) this is
a fresh `vftwin plan TASK`'s work: its plan() (everything in `stats.time_s`, and the plan
file's document after it), not the imports or the plugin discovery. PYTHONHASHSEED=0 makes
the count repeat to a few hundred instructions in a million. To compare two checkouts, run
each with PYTHONPATH set to it and a cache folder of its own.
"""

from __future__ import annotations

import operator
import sys

from vftwin.planner import api
from vftwin.plugins import registry

if __name__ == "__main__":
    if len(sys.argv) != 2 or sys.argv[1].startswith("-"):
        raise SystemExit(__doc__)
    registry()
    doc = operator.methodcaller("plan", sys.argv[1])(api)
    print(f"{sys.argv[1]}: {doc.status}, time_s {doc.stats['time_s']:.6f}")
