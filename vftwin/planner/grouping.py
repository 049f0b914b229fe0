"""Fewer chain switches at the same cost: a plan's runs of consecutive slides regrouped by finger.

A slide keeps the object on the other finger's high pad (that finger's closed chain), so two
consecutive slides along different fingers switch chains: the pad that carried the object
lets go and the other takes it over. That is the step the twin's slides fail at
(docs/slide_twin.md: every model-feasible slide the atlas saw fail was such a switch).
Slides along the two fingers commute in the model (each changes only its own d), so within a
run of consecutive slides the search's choice among equally cheap orders is arbitrary (ties
in f). `regroup_slides` puts each run's slides along one finger first, then the other's, each
finger's own slides in their order, when the model and every constraint accept each state on
the way (replayed through them) and the run ends in the same state; otherwise the run stays as
it was. The plan's cost and final state do not change.

`first`: the finger the robot slid along last before the plan starts (a controller
re-planning after a slide that fell short), which then leads a plan that starts with slides.
"""

from __future__ import annotations

from collections.abc import Sequence

from vftwin.model.grasp import GraspState
from vftwin.planner.problem import Problem
from vftwin.planner.replay import replay


def switches(sides: Sequence[str | None], first: str | None = None) -> int:
    """Chain switches along a sequence of slide fingers (None: not a slide)."""
    n, last = 0, first
    for s in sides:
        if s is not None and last is not None and s != last:
            n += 1
        last = s
    return n


def _slide_side(problem: Problem, action: str) -> str | None:
    """The finger a built-in-style slide moves along, None for anything else."""
    prim = next((p for p in problem.primitives if p.name == action), None)
    if prim is None or getattr(prim, "family", None) != "slide":
        return None
    side = getattr(prim, "side", None)
    return side if side in ("left", "right") else None


def regroup_slides(problem: Problem, actions: Sequence[str], states: Sequence[GraspState],
                   first: str | None = None) -> tuple[list[str], list[GraspState]]:
    """(actions, states) with each run of slides grouped by finger (see the module's text);
    `states` holds the start state first, one per action after it."""
    side = {a: _slide_side(problem, a) for a in set(actions)}
    out_a: list[str] = []
    out_s: list[GraspState] = [states[0]]
    i = 0
    while i < len(actions):
        if side[actions[i]] is None:
            out_a.append(actions[i])
            out_s.append(states[i + 1])
            i += 1
            continue
        j = i
        while j < len(actions) and side[actions[j]] is not None:
            j += 1
        run = list(actions[i:j])
        before = first if i == 0 else None
        best, best_states = run, list(states[i + 1:j + 1])
        best_n = switches([side[a] for a in run], before)
        leads = [before] if before else []
        leads += [s for s in (side[run[0]], "right" if side[run[0]] == "left" else "left")
                  if s not in leads]
        for lead in leads:
            cand = ([a for a in run if side[a] == lead]
                    + [a for a in run if side[a] != lead])
            n = switches([side[a] for a in cand], before)
            if n >= best_n:
                continue
            # the run, and the step after it (a constraint may read its previous action)
            got, why = replay(problem, [*cand, *actions[j:j + 1]], start=out_s[-1],
                              last=out_a[-1] if out_a else None)
            if why is not None or got[len(cand)] != states[j]:
                continue
            best, best_states, best_n = cand, got[1:len(cand) + 1], n
        out_a += best
        out_s += best_states
        i = j
    return out_a, out_s
