"""The physics model's constraints (docs/model.md, "Named models"): a rotation must roll
inside the pads' friction cones and within the joint limits along the whole roll, a pivot
needs the pads engaged far enough from the fingertips, and pivots and slides need the fingers
near parallel. Thresholds: the hand file's
"physics" block; the reference model (vftwin/data/models/reference.json) switches them off."""

from __future__ import annotations

import math
from dataclasses import dataclass

from vftwin.hookspecs import hookimpl
from vftwin.model.grasp import SIDES, GraspSpace, GraspState
from vftwin.model.rolling import roll_angles, roll_slope
from vftwin.planner.problem import Problem

EPS = 1e-9


def _kinds(problem: Problem) -> tuple[dict[str, bool], frozenset[str], frozenset[str]]:
    """(rotation name -> ccw for the built-in kind, pivot-family names, slide-family names) of
    the problem's primitives, worked out once per problem (every successor asks)."""
    got = problem.__dict__.get("_physics_kinds")
    if got is None:
        rot = {p.name: bool(p.ccw) for p in problem.primitives
               if p.family == "rotate" and hasattr(p, "ccw")}
        piv = frozenset(p.name for p in problem.primitives if p.family == "pivot")
        sli = frozenset(p.name for p in problem.primitives if p.family == "slide")
        got = problem.__dict__["_physics_kinds"] = (rot, piv, sli)
    return got


def rotation_sense(problem: Problem, action: str) -> bool | None:
    """ccw (True/False) when `action` is a rotation of the built-in kind, else None."""
    return _kinds(problem)[0].get(action)


def is_pivot(problem: Problem, action: str) -> bool:
    """Whether `action` is a primitive of the pivot family (a plugin's pivot included)."""
    return action in _kinds(problem)[1]


def is_slide(problem: Problem, action: str) -> bool:
    """Whether `action` is a primitive of the slide family (a plugin's slide included)."""
    return action in _kinds(problem)[2]


def finger_skew(problem: Problem, s: GraspState) -> float | None:
    """How far (rad) the fingers are from parallel in `s`, or None when no finger angles hold
    it (the primitive's own rule refuses such a state)."""
    a = problem.angles(s)
    return None if a is None else abs(a[0] - a[1])


def _cache(space: GraspSpace, name: str) -> dict:
    """A per-grasp-space table (it is per object and hand, like the results it holds)."""
    return space.__dict__.setdefault(name, {})


@dataclass(frozen=True)
class RollFriction:
    name: str = "roll_friction"
    description: str = (
        "a rotation rolls about one corner on each pad only if the line between them lies in "
        "both friction cones: mu_high x object friction >= roll_friction_margin x its slope "
        "(hand file physics block)")
    default_enabled: bool = True
    uses_last_action: bool = False

    def cuts_rotation(self, problem: Problem, gid: int, ccw: bool) -> bool:
        """Whether this constraint cuts every rotation `ccw` from grasp `gid` (it does not
        depend on d or z: the unfold heuristic's walks skip such rotations)."""
        return self._need(problem, gid, ccw) > problem.hand.mu_high * problem.obj.friction + EPS

    @staticmethod
    def _need(problem: Problem, gid: int, ccw: bool) -> float:
        tab = _cache(problem.space, "_roll_slope")
        k = (gid, ccw)
        if k not in tab:
            tab[k] = roll_slope(problem.space, gid, ccw)
        return problem.hand.roll_friction_margin * tab[k]

    def check(self, problem: Problem, parent: GraspState, action: str, child: GraspState,
              parent_action: str | None) -> str | None:
        ccw = rotation_sense(problem, action)
        if ccw is None:
            return None
        sp, hand = problem.space, problem.hand
        need = self._need(problem, parent.grasp, ccw)
        mu = hand.mu_high * problem.obj.friction
        if mu + EPS >= need:
            return None
        g = sp.grasps[parent.grasp]
        length = need / hand.roll_friction_margin * g.width
        return (f"rolling this {length * 1e3:.0f} x {g.width * 1e3:.0f} mm cross-section needs "
                f"mu >= {need:.2f}, the pads have {mu:.2f}")


@dataclass(frozen=True)
class RollJointLimits:
    name: str = "roll_joint_limits"
    description: str = (
        "a rotation keeps both fingers roll_path_margin inside the joint limits along the "
        "whole roll (the four-bar of the two corners it rolls about) and ends at least "
        "roll_end_margin inside them (rad, hand file physics block)")
    default_enabled: bool = True
    uses_last_action: bool = False

    def check(self, problem: Problem, parent: GraspState, action: str, child: GraspState,
              parent_action: str | None) -> str | None:
        ccw = rotation_sense(problem, action)
        if ccw is None:
            return None
        tab = _cache(problem.space, "_roll_limits")
        k = (parent.grasp, parent.d_left, parent.d_right, ccw)
        if k not in tab:
            tab[k] = self._why(problem, parent, ccw)
        return tab[k]

    @staticmethod
    def _why(problem: Problem, s: GraspState, ccw: bool) -> str | None:
        hand = problem.hand
        theta = problem.angles(s)
        if theta is None:
            return "no finger angles hold the object before the roll"
        path = roll_angles(problem.space, s, ccw, theta)
        if path is None:
            return "the corners cannot stay on both pads along the roll (the linkage locks)"
        lmax, rmin = float(path.theta_left.max()), float(path.theta_right.min())
        pm = hand.roll_path_margin
        lmax_ok, rmin_ok = hand.theta_left_max - pm, hand.theta_right_min + pm
        if lmax > lmax_ok + EPS or rmin < rmin_ok - EPS:
            which = (f"left finger reaches {lmax:.3f} rad (limit {hand.theta_left_max}, margin "
                     f"{pm:g})" if lmax > lmax_ok + EPS else
                     f"right finger reaches {rmin:.3f} rad (limit {hand.theta_right_min}, "
                     f"margin {pm:g})")
            return f"along the roll the {which}"
        m = hand.roll_end_margin
        el, er = float(path.theta_left[-1]), float(path.theta_right[-1])
        if el > hand.theta_left_max - m + EPS or er < hand.theta_right_min + m - EPS:
            return (f"the roll ends within {m:.2f} rad of a joint limit (left {el:.2f}, "
                    f"right {er:.2f} rad)")
        return None


@dataclass(frozen=True)
class PivotEngagement:
    name: str = "pivot_engagement"
    description: str = (
        "a pivot needs each pad's contact to reach at least pivot_engagement (m, hand file "
        "physics block) in from the fingertip: objects held on the pads' last millimetres "
        "slide out in the pivot's low stage")
    default_enabled: bool = True
    uses_last_action: bool = False

    def check(self, problem: Problem, parent: GraspState, action: str, child: GraspState,
              parent_action: str | None) -> str | None:
        if not is_pivot(problem, action):
            return None
        hand = problem.hand
        for side in SIDES:
            reach = hand.finger_length - parent.d(side)
            if reach < hand.pivot_engagement - EPS:
                return (f"the {side} contact reaches {reach * 1e3:.0f} mm in from the fingertip,"
                        f" a pivot needs {hand.pivot_engagement * 1e3:.0f} mm")
        return None


@dataclass(frozen=True)
class PivotFingerSkew:
    name: str = "pivot_finger_skew"
    description: str = (
        "a pivot needs the fingers within pivot_max_skew (rad, hand file physics block) of "
        "parallel: two low pads at a larger angle wedge the object out in the low stage")
    default_enabled: bool = True
    uses_last_action: bool = False

    def check(self, problem: Problem, parent: GraspState, action: str, child: GraspState,
              parent_action: str | None) -> str | None:
        if not is_pivot(problem, action):
            return None
        skew = finger_skew(problem, parent)
        if skew is not None and skew > problem.hand.pivot_max_skew + EPS:
            return (f"the fingers are {math.degrees(skew):.1f} deg from parallel, a pivot needs "
                    f"at most {math.degrees(problem.hand.pivot_max_skew):.1f} deg")
        return None


@dataclass(frozen=True)
class SlideFingerSkew:
    name: str = "slide_finger_skew"
    description: str = (
        "a slide needs the fingers within slide_max_skew (rad, hand file physics block) of "
        "parallel, before and after it: far from parallel the object slides out or the slide "
        "lands off target (atlas)")
    default_enabled: bool = True
    uses_last_action: bool = False

    def check(self, problem: Problem, parent: GraspState, action: str, child: GraspState,
              parent_action: str | None) -> str | None:
        if not is_slide(problem, action):
            return None
        lim = problem.hand.slide_max_skew
        for when, s in (("before", parent), ("after", child)):
            skew = finger_skew(problem, s)
            if skew is not None and skew > lim + EPS:
                return (f"{when} the slide the fingers are {math.degrees(skew):.1f} deg from "
                        f"parallel, a slide needs at most {math.degrees(lim):.1f} deg")
        return None


@hookimpl
def vftwin_register_constraints(register) -> None:
    register(RollFriction())
    register(RollJointLimits())
    register(PivotEngagement())
    register(PivotFingerSkew())
    register(SlideFingerSkew())
