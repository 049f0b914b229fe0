"""Plan files of the authors' own plans: each solved task's action sequence from the paper
(tests/data/paper_tasks.json, `reference.actions`) replayed through a planner model from
the task's start grasp, written as a plan file the twin executes (`vftwin simulate FILE`).
A sequence the model refuses is reported with the step and the reason, and not written.

    python tools/paper_plans.py OUT_DIR [--model reference] [--tasks T ...]
        [--paper tests/data/paper_tasks.json]

Exit 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.errors import VftwinError  # noqa: E402

PAPER = ROOT / "tests" / "data" / "paper_tasks.json"  # the copy of ../shared/bench's


def main(argv: list[str] | None = None) -> int:
    from vftwin.planner.api import make_problem, replay
    from vftwin.planner.planfile import build_plan
    from vftwin.planner.search import SearchResult
    from vftwin.storage import atomic_write_json, read_json

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", type=Path)
    ap.add_argument("--model", default="reference")
    ap.add_argument("--tasks", nargs="*", help="task ids (default: every solved one)")
    ap.add_argument("--paper", type=Path, default=PAPER)
    a = ap.parse_args(argv)
    try:
        doc = read_json(a.paper, "paper tasks")
        tasks = [t for t in doc["tasks"] if t["reference"]["status"] == "solved"
                 and (not a.tasks or t["id"] in a.tasks)]
        a.out.mkdir(parents=True, exist_ok=True)
        for t in tasks:
            actions = list(t["reference"]["actions"])
            p = make_problem(t["id"], model=a.model)
            states, why = replay(p, actions)
            if why:
                print(f"{t['id']}: not written: {why}")
                continue
            by_name = {x.name: x for x in p.primitives}
            cost = sum(float(by_name[x].cost(p)) for x in actions)
            res = SearchResult("solved", actions, states, cost, {}, "the authors' plan, replayed")
            plan = build_plan(p, res, strategy="authors", heuristic="none", weight=1.0)
            path = a.out / (t["id"].replace("/", "__") + ".json")
            atomic_write_json(path, plan.to_json())
            print(f"{t['id']}: {len(actions)} steps, cost {cost:g} -> {path}")
    except (VftwinError, KeyError, TypeError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
