"""Why a task has no plan: what the search cut, what is blocked at the start, how close it got.

The search (search.py) counts every successor it cuts, keyed by what cut it (`pruned_by`):

* a constraint's name (`workspace`, `min_contact_area`, `nothing_after_pivot`, a plugin's):
  the constraint's `check` returned a reason;
* `"<primitive> (own rule)"`: the primitive's `successor` returned None (its own limits: a
  slide's joint limits, a move's or the pivot's clearance above the table, ...);
* `"dead end (heuristic h = inf)"`: the heuristic proved that no plan continues from a
  generated state (counted in `generated` too; or from the start, then never expanded).

The lattice never rejects a state (it only snaps), so it has no key. A result without a
plan (infeasible, or partial when the budget ran out) also carries `closest` (the reached
state with the most overlap with the goals), found after the search from memoised overlaps.

What a person needs on top is added by `explain` (called by `api.plan`, so by `vftwin plan`,
plan files and campaigns; not by `api.solve`, which re-planning controllers and the benchmark
call): `blocked_at_start` (each primitive that cannot be applied at the start: by what, and
why in one line: a constraint's reason or the primitive's optional `blocked(problem,
state)`), `allowed_at_start`, `pruned_examples` (one reason for each key of `pruned_by`),
`unreachable_goals`, and `one_line` as the message of an infeasible result.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from vftwin.model.grasp import GraspState
from vftwin.planner.problem import Problem
from vftwin.plugin_calls import plugin_call

if TYPE_CHECKING:
    from vftwin.planner.search import SearchResult

DEAD_END = "dead end (heuristic h = inf)"
OWN_RULE = " (own rule)"
FAMILY_NOUNS = {"slide": "slide", "rotate": "rotation", "move": "move", "pivot": "pivot",
                "palm": "palm step"}


def own_rule(primitive: str) -> str:
    """The `pruned_by` key of a primitive's own limits."""
    return primitive + OWN_RULE


def own_reason(problem: Problem, prim: Any, state: GraspState) -> str:
    """The primitive's one-line reason why it has no successor from `state` (its optional
    `blocked`), or a plain statement when it gives none."""
    fn = getattr(prim, "blocked", None)
    problem = problem.at_state(state)  # an actuated palm: the problem at the state's width
    why = plugin_call(f"primitive {prim.name!r} blocked()", fn, problem, state) if fn else None
    return str(why) if why else f"{prim.name}: no successor here (its own rule gives no reason)"


def grasp_wide_cut(problem: Problem, prim: Any, start: GraspState) -> tuple[str, str] | None:
    """(constraint, reason) when a constraint cuts this rotation from the start's grasp for
    every d and z (its optional `cuts_rotation`, which the unfold heuristic uses too), so no
    slide or move first can help; None otherwise."""
    ccw = getattr(prim, "ccw", None)
    if prim.family != "rotate" or ccw is None:
        return None
    for con in problem.constraints:
        cuts = getattr(con, "cuts_rotation", None)
        if cuts is None or not plugin_call(f"constraint {con.name!r} cuts_rotation()", cuts,
                                           problem, start.grasp, bool(ccw)):
            continue
        why = plugin_call(f"constraint {con.name!r} check()", con.check, problem, start,
                          prim.name, start, None)
        return con.name, f"{why or con.description} (from this grasp, whatever d and z)"
    return None


def start_primitives(problem: Problem, start: GraspState
                     ) -> tuple[dict[str, dict[str, str]], dict[str, str]]:
    """({primitive: {"family", "by", "reason"}} for those blocked at `start`, {the others:
    their family}). `by` is a constraint's name or "own rule"."""
    blocked: dict[str, dict[str, str]] = {}
    allowed: dict[str, str] = {}
    for prim in problem.primitives:
        child = plugin_call(f"primitive {prim.name!r} successor()", prim.successor, problem,
                            start)
        whole = grasp_wide_cut(problem, prim, start)
        if whole is not None:  # cut from this grasp whatever d and z: the deeper reason
            blocked[prim.name] = {"family": prim.family, "by": whole[0], "reason": whole[1]}
            continue
        if child is None:
            blocked[prim.name] = {"family": prim.family, "by": "own rule",
                                  "reason": own_reason(problem, prim, start)}
            continue
        for con in problem.constraints:
            why = plugin_call(f"constraint {con.name!r} check()", con.check, problem, start,
                              prim.name, child, None)
            if why is not None:
                blocked[prim.name] = {"family": prim.family, "by": con.name, "reason": str(why)}
                break
        else:
            allowed[prim.name] = prim.family
    return blocked, allowed


def examples(problem: Problem, first_cut: Mapping[str, Any]) -> dict[str, str]:
    """One reason for each kind of cut: the constraint's reason, or the primitive's own
    (`blocked`) at the first state where it was cut."""
    out: dict[str, str] = {}
    for key, ex in first_cut.items():
        out[key] = own_reason(problem, *ex) if isinstance(ex, tuple) else str(ex)
    return out


def closest_key(problem: Problem, g_best: Mapping[Any, float]) -> tuple[Any, float]:
    """The reached node with the most goal overlap (the two fingers' sum), ties to the lower
    cost, then the lower paper's objective; and its cost. Found after the search from the
    overlaps it has already computed (memoised), so the search itself pays nothing; the
    objective is computed for the ties only."""
    overlap = problem.overlap
    best_ov, ties = -1.0, []
    for key, g in g_best.items():
        s = key[0]
        ov = overlap(s.grasp, "left", s.d_left, s.z) + overlap(s.grasp, "right", s.d_right, s.z)
        if ov > best_ov + 1e-12:
            best_ov, ties = ov, [(g, key)]
        elif ov >= best_ov - 1e-12:
            ties.append((g, key))
    g_min = min(g for g, _ in ties)
    cheapest = [k for g, k in ties if g <= g_min + 1e-9]
    key = cheapest[0] if len(cheapest) == 1 else min(
        cheapest, key=lambda k: problem.objective(k[0], g_best[k]))
    return key, g_best[key]


def describe_closest(problem: Problem, closest: dict[str, Any], s: GraspState) -> None:
    """`stats.closest` completed for a person: how it was chosen, the objective, the state."""
    closest["by"] = "goal overlap (sum of both fingers), then cost, then the paper's objective"
    closest["objective"] = round(problem.objective(s, closest["cost"]), 6)
    closest["state"] = {**problem.space.grasps[s.grasp].describe(), "d_left": s.d_left,
                        "d_right": s.d_right, "z": s.z}


BUILT_IN_FAMILIES = frozenset({"slide", "move", "rotate", "pivot"})


def unreachable_goals(problem: Problem, start: GraspState) -> dict[str, Any] | None:
    """Goals on faces no pad can touch: with the built-in families and nothing after a
    pivot, the pads only ever touch the faces of the grasps rotations reach from the start
    (slides and moves keep the faces, a pivot keeps them too and ends the plan). None when
    that does not hold here: a plugin primitive of another family that does not declare
    `keeps_faces = True` (it may change the faces: a regrasp does), or pivots followed by
    more."""
    unknown = [p.name for p in problem.primitives
               if p.family not in BUILT_IN_FAMILIES
               and getattr(p, "keeps_faces", False) is not True]
    pivots = {p.name for p in problem.primitives if p.family == "pivot"}
    if unknown or not pivots <= problem.terminal_actions:
        return None
    sp = problem.space
    seen, todo = {start.grasp}, [start.grasp]
    while todo:
        g = todo.pop()
        for ccw in (True, False):
            r = sp.rotation(g, ccw)
            if r is not None and r.grasp not in seen:
                seen.add(r.grasp)
                todo.append(r.grasp)
    faces = sorted({sp.grasps[g].face(side) for g in seen for side in ("left", "right")})
    goals = {name: problem.obj.regions[name].face for name in problem.task.goals
             if problem.obj.regions[name].face not in faces}
    return {"goals": goals, "touchable_faces": faces} if goals else None


def goal_problems(problem: Problem) -> dict[str, Any] | None:
    """What makes the goals unreachable by themselves, whatever the start: goal regions too
    small to hold `1 - goal_tol` of the smallest contact the planner allows, and goals with
    no region on the face opposite (both pads must end in goal regions, on opposite faces).
    None when neither."""
    obj, sp = problem.obj, problem.space
    need = (1.0 - problem.goal_tol) * problem.min_contact_area
    small = {g: obj.regions[g].polygon.area for g in problem.task.goals
             if obj.regions[g].polygon.area < need}
    faces = {obj.regions[g].face for g in problem.task.goals if g not in small}
    paired = any(sp.opposite(f) in faces for f in faces)
    out: dict[str, Any] = {}
    if small:
        out["too_small"] = {"regions": small, "needed_m2": need}
    if not paired:
        out["no_opposite_pair"] = {
            "faces": sorted(faces),
            "opposite": sorted({o for f in faces if (o := sp.opposite(f)) is not None})}
    return out or None


def explain(problem: Problem, result: SearchResult) -> None:
    """Add to a result without a plan what a person needs to see why (module docstring):
    `blocked_at_start`, `allowed_at_start`, `pruned_examples`, `unreachable_goals`, and for an
    infeasible one the one line as its message. `explain_s` is its time (after the plan,
    not in `time_s`). A solved result is left as it is."""
    if result.status == "solved":
        return
    t = time.perf_counter()
    st = result.stats
    start = result.states[0]
    st["blocked_at_start"], st["allowed_at_start"] = start_primitives(problem, start)
    st["pruned_examples"] = examples(problem, result.cuts)
    if result.closest is not None and "closest" in st:
        describe_closest(problem, st["closest"], result.closest)
    u = unreachable_goals(problem, start)
    if u:
        st["unreachable_goals"] = u
    gp = goal_problems(problem)
    if gp:
        st["goal_problems"] = gp
    if result.status == "infeasible":
        result.message = one_line(st) + palm_clause(problem, st)
    st["explain_s"] = time.perf_counter() - t


def palm_clause(problem: Problem, stats: Mapping[str, Any]) -> str:
    """For an actuated palm, the widths the search held the object at against the palm's
    range (so a reader sees whether the palm was the limit); nothing for a fixed palm."""
    drive = problem.hand.palm_actuation
    widths = stats.get("palm_widths")
    if drive is None or not widths:
        return ""
    lo, hi = min(widths), max(widths)
    at = f"{lo * 1e3:.0f} mm" if lo == hi else f"{lo * 1e3:.0f}-{hi * 1e3:.0f} mm"
    ends = [e for e, w in (("its narrowest", drive.lo), ("its widest", drive.hi))
            if abs(w - lo) > 1e-9 and abs(w - hi) > 1e-9]
    note = f" ({' and '.join(ends)} never held the object)" if ends else " (all of it)"
    return (f"; the palm held the object at {at} of its range "
            f"[{drive.lo * 1e3:.0f}, {drive.hi * 1e3:.0f}] mm{note}")


# -- the one line ---------------------------------------------------------------------------
def _noun(family: str, plural: bool = False) -> str:
    n = FAMILY_NOUNS.get(family, family)
    return n + "s" if plural else n


def start_clauses(stats: Mapping[str, Any]) -> list[str]:
    """One clause per family none of whose primitives can be applied at the start."""
    blocked: Mapping[str, Mapping[str, str]] = stats.get("blocked_at_start", {})
    open_families = set(stats.get("allowed_at_start", {}).values())
    fams: dict[str, list[str]] = {}
    for name, b in blocked.items():
        fams.setdefault(b["family"], []).append(name)
    out = []
    for fam, names in fams.items():
        if fam in open_families:
            continue
        bys = {blocked[n]["by"] for n in names}
        first = blocked[names[0]]
        by = "its own rule" if first["by"] == "own rule" else first["by"]
        if len(names) == 1:
            out.append(f"the {_noun(fam)} is blocked at the start by {by}: {first['reason']}")
        elif len(bys) == 1:
            out.append(f"every {_noun(fam)} from the start is blocked by {by}: "
                       f"{_merge([blocked[n]['reason'] for n in names])}")
        else:
            each = ", ".join(f"{n} by {blocked[n]['by']}: {blocked[n]['reason']}" for n in names)
            out.append(f"every {_noun(fam)} from the start is blocked ({each})")
    return out


def _merge(reasons: list[str]) -> str:
    """The distinct reasons, in order, joined."""
    return " / ".join(dict.fromkeys(reasons))


def _everywhere(stats: Mapping[str, Any], keys: list[str]) -> str:
    """`keys` (own-rule cuts made in every expanded state) as families where a family's
    every primitive is among them: "every rotation, every move and the pivot"."""
    names = [k[: -len(OWN_RULE)] for k in keys if k.endswith(OWN_RULE)]
    fam_of = {**stats.get("allowed_at_start", {}),
              **{n: b["family"] for n, b in stats.get("blocked_at_start", {}).items()}}
    members: dict[str, list[str]] = {}
    for n, f in fam_of.items():
        members.setdefault(f, []).append(n)
    out, done = [], set()
    for n in names:
        f = fam_of.get(n)
        if f is None or n in done:
            continue
        if set(members[f]) <= set(names):
            out.append(f"the {_noun(f)}" if len(members[f]) == 1 else f"every {_noun(f)}")
            done.update(members[f])
        else:
            out.append(n)
            done.add(n)
    out += [k for k in keys if not k.endswith(OWN_RULE)]
    return ", ".join(out[:-1]) + " and " + out[-1] if len(out) > 1 else out[0]


def search_clause(stats: Mapping[str, Any], top: int = 3) -> str | None:
    """The search's cuts: what its own rule blocked in every expanded state, then the
    largest other cuts with their counts (examples: `pruned_examples`)."""
    pruned: Mapping[str, int] = stats.get("pruned_by", {})
    n = stats.get("expanded", 0)
    if not pruned or not n:
        return None
    everywhere = [k for k, c in pruned.items() if c >= n and k != DEAD_END]
    rest = sorted(((k, c) for k, c in pruned.items() if k not in everywhere),
                  key=lambda kc: -kc[1])
    out = f"the search expanded {n} state{'s' * (n != 1)}"
    if everywhere:
        out += f", in {'all' if n > 1 else 'it'}: {_everywhere(stats, everywhere)} blocked"
    if rest:
        more = len(rest) - top
        out += (", other cuts: " if everywhere else ", cuts: ")
        out += ", ".join(f"{k} {c}" for k, c in rest[:top])
        out += f" and {more} more kinds" if more > 0 else ""
    return out


def goal_clauses(stats: Mapping[str, Any]) -> list[str]:
    out = []
    gp = stats.get("goal_problems") or {}
    small = gp.get("too_small")
    if small:
        each = ", ".join(f"{g} ({a * 1e6:.0f} mm²)" for g, a in small["regions"].items())
        out.append(f"goal region{'s' * (len(small['regions']) > 1)} {each} cannot hold a "
                   f"contact (at least {small['needed_m2'] * 1e6:.0f} mm² of the smallest "
                   "contact the planner allows must lie in a goal)")
    if "no_opposite_pair" in gp:
        faces, opp = gp["no_opposite_pair"]["faces"], gp["no_opposite_pair"]["opposite"]
        on = (f"face{'s' * (len(faces) > 1)} {', '.join(faces)} only" if faces
              else "no face that can hold a contact")
        where = f"face {' or '.join(opp)}" if opp else "a face opposite one of them"
        out.append(f"the goals are on {on}: both pads must end in goal regions on opposite "
                   f"faces (add a goal region on {where})")
    u = stats.get("unreachable_goals")
    if u:
        each = ", ".join(f"{g} on face {f}" for g, f in u["goals"].items())
        out.append(f"no pad can ever touch the face of goal{'s' * (len(u['goals']) > 1)} "
                   f"{each} (the start's rotations reach faces "
                   f"{', '.join(u['touchable_faces'])} only)")
    return out


def closest_clause(stats: Mapping[str, Any]) -> str | None:
    c = stats.get("closest")
    if not c:
        return None
    ov = c["overlap"]
    steps = c.get("steps", len(c.get("actions", [])))
    return (f"closest: overlap {ov['left']:.2f}/{ov['right']:.2f} after {steps} "
            f"step{'s' * (steps != 1)}")


def proved_at_start(stats: Mapping[str, Any]) -> bool:
    """The heuristic's bound was infinite at the start: nothing was expanded."""
    return not stats.get("expanded") and DEAD_END in stats.get("pruned_by", {})


def one_line(stats: Mapping[str, Any]) -> str:
    """What stopped the search, in one line: the goals no pad can touch, the families
    blocked at the start, the search's cuts, the closest state."""
    head = ("infeasible (the heuristic's lower bound is infinite at the start: no search "
            "needed)" if proved_at_start(stats) else "infeasible")
    parts = goal_clauses(stats) + start_clauses(stats)
    s = search_clause(stats)
    if s:
        parts.append(s)
    if not parts:
        parts.append("search space exhausted: no sequence of primitives reaches the goal "
                     "regions")
    c = closest_clause(stats)
    if c:
        parts.append(c)
    return head + ": " + "; ".join(parts)
