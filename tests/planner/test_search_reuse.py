"""A state the search expands again (under another search key: another last action, or a
re-opening) reuses its successors and the verdicts of constraints that do not read the last
action (vftwin/planner/search.py); the cuts are counted as if each had been asked again."""

from __future__ import annotations

from collections import Counter

from vftwin.planner.api import make_problem
from vftwin.planner.search import best_first
from vftwin.plugins import registry


class Counting:
    """A constraint that counts what it is asked, and refuses the actions in `refuses`."""

    families = None

    def __init__(self, name: str, uses_last_action: bool, refuses: frozenset[str] = frozenset()):
        self.name, self.uses_last_action, self.refuses = name, uses_last_action, refuses
        self.asked: Counter[tuple[object, str]] = Counter()

    def memory(self, action: str | None) -> None:
        return None  # reads the last action, but remembers nothing of it: no new keys

    def check(self, problem, parent, action, child, parent_action):
        self.asked[(parent, action)] += 1
        return "refused by the test" if action in self.refuses else None


def _dijkstra(problem):
    reg = registry()
    return best_first(problem, reg.get("heuristic", "zero").make(problem),
                      reg.get("strategy", "dijkstra"))


def test_a_history_free_verdict_is_asked_once_per_step_and_its_cuts_counted_every_time():
    p = make_problem("square_prism/1")
    history = Counting("reads_history", uses_last_action=True)
    free = Counting("history_free", uses_last_action=False, refuses=frozenset({"move_up"}))
    p.constraints = [*p.constraints, history, free]
    r = _dijkstra(p)
    assert "move_up" not in r.actions  # (without move_up the task has no plan)
    # the physics model's chain memory makes Dijkstra expand states again: the constraint
    # that reads the last action is asked again, the other one is not
    assert max(history.asked.values()) > 1
    assert max(free.asked.values()) == 1
    assert set(free.asked) == set(history.asked)
    # every time the search reached a move_up (asked the constraint before it), the refusal
    # counts, as it would if it had been asked again
    asked_move_up = sum(n for (_, a), n in history.asked.items() if a == "move_up")
    assert r.stats["pruned_by"]["history_free"] == asked_move_up > 0


def test_reuse_leaves_the_plan_and_the_cuts_as_a_search_that_asks_every_time():
    def plan(uses_last_action: bool):
        p = make_problem("hexagonal_prism_short/1")
        p.constraints = [*p.constraints,
                         Counting("probe", uses_last_action, frozenset({"move_down"}))]
        return _dijkstra(p)

    reused, asked = plan(False), plan(True)
    assert (reused.status, reused.actions, reused.cost) == (asked.status, asked.actions,
                                                            asked.cost)
    for k in ("expanded", "generated", "reopened", "dead_ends", "pruned_by"):
        assert reused.stats[k] == asked.stats[k], k
