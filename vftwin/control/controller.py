"""The re-planning controller: given the task and a measured state, the next primitive.

After every primitive the robot (or the twin) measures the grasp and calls `next`. The
controller estimates the planner's state from the measurement (vftwin/control/estimate.py)
and compares it with what its current plan predicted for this moment. It keeps the plan when
the faces are the predicted ones and the estimate is within the thresholds (`position_m` on
d_left, d_right and z; `angle_rad` on the distal direction), and beyond them too while the
faces are the predicted ones and the plan it was given has steps left (`follow_plan`:
docs/risk.md, "Closed loop"); otherwise (other faces, the plan spent outside the goals) it
re-plans from the estimate (a `Problem` whose start is the measured state: its lattice is
anchored there). A
slide that fell short gets another slide because the planner, started where the object really
is, says so; there are no special cases.

It stops when the measured footprints are inside the goal regions, when a re-plan finds no
plan (the planner's reason; while the faces are the predicted ones and the current plan has
steps left, it keeps that plan instead and records why: `kept_plan`), when the model
already has the estimate in the goals, when a pad lost contact, when the rest is worth less
than the overlap held (`value_stop`), when a correction stalls (`correction_stall`), when a
correction's next step slides a finger already in its goal (`stop_in_goal_slides`), or after
`max_steps` primitives. Every decision is recorded (`decisions`).
The controller never imports PyBullet.

A measured state is checked against its schema and against the object and the hand before
it is used (vftwin/control/estimate.py, `check_plausible`). Between calls of `vftwin next`
the memory file (vftwin/schemas/memory.py) is read back through its schema and consistency
checks, and `memory_lock` holds an exclusive lock on it from the load to the save, so two
calls on one file apply one after the other.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from vftwin.control.estimate import Estimate, as_measured, estimate_state
from vftwin.control.settings import REPLANNING, ControlSettings, resolutions_for
from vftwin.errors import InfeasibleError, InputError, PluginError
from vftwin.model.grasp import GraspSpace, GraspState, face_direction
from vftwin.model.hand import Hand, hand_from_spec
from vftwin.model.objects import ObjectModel, StartGrasp, Task, object_from_spec
from vftwin.planner.settings import RESOLUTION
from vftwin.schemas.measured import MeasuredState
from vftwin.schemas.memory import MEMORY_SCHEMA, ControllerMemory, check_memory
from vftwin.schemas.plan import PlanStep
from vftwin.schemas.validate import parse
from vftwin.storage import flock_waiting

DECISION_SCHEMA = "vftwin-next/1"
MEMORY_MAX_DEPTH = 64  # nesting levels of a memory file (what the controller writes: under 12)
LOCK_TIMEOUT_S = 300.0  # waiting for another `vftwin next` on the same memory file, at most
LOCK_POLL_S = 0.01
STALL_GAIN = 0.005  # a correction's k steps that raise the overlap by no more: stalled
DISTAL_TOL = 1e-3  # |length - 1| of a memory's predicted distal direction (written: 1e-9)


def steps_success(steps: list[dict[str, Any]]) -> float:
    """The predicted success of plan steps: the product of their `predicted_success` (a step
    without one counts 1)."""
    return math.prod(float(d.get("predicted_success") or 1.0) for d in steps)


@dataclass
class Decision:
    """What `next` returns: a step to execute (`action` "step") or "stop" with `reason`."""

    action: str
    reason: str
    step: PlanStep | None  # the plan step record (what the twin's executors are given)
    record: dict[str, Any]

    def to_json(self) -> dict[str, Any]:
        step = None if self.step is None else self.step.to_json()
        return {"schema": DECISION_SCHEMA, "action": self.action, "reason": self.reason,
                "step": step, "decision": self.record}


@dataclass
class Memory:
    """What the controller carries between calls (saved by `vftwin next --memory`)."""

    steps: list[dict[str, Any]] = field(default_factory=list)  # the current plan's steps
    next_index: int = 0  # the current plan's next step
    expected: dict[str, Any] | None = None  # snapshot the plan predicts now
    executed: int = 0
    replans: int = 0
    planning_time_s: float = 0.0
    planning_nodes: int = 0  # search expansions of the re-plans so far
    cost_executed: float = 0.0
    done: bool = False
    last_replan_cost: float | None = None  # cost to go of the plan the last re-plan made
    decisions: list[dict[str, Any]] = field(default_factory=list)


class Controller:
    """`Controller(task, hand).next(measured_state)`: the next primitive and its command.

    `task` is a catalog task id (`square_prism/2`, found in `catalog_dirs`) or a `Task` of
    `obj`; `hand` a hand name, file or `Hand`. `plan` (a plan-file document) seeds the current
    plan; without it the first call plans from the first measurement."""

    def __init__(self, task: str | Task, hand: str | Hand = "reference", *,
                 obj: ObjectModel | None = None, catalog_dirs: list[str] | None = None,
                 plan: dict[str, Any] | None = None,
                 settings: ControlSettings | None = None, context: Any = None) -> None:
        from vftwin.planner import reuse

        # what its re-plans reuse (vftwin/planner/reuse.py); None: the process's own
        self.context = ctx = reuse.context(context)
        if isinstance(task, str):
            obj, task, _ = ctx.catalog_task(task, catalog_dirs)
        elif obj is None:
            raise InputError("a Task needs its object (obj=)")
        self.obj: ObjectModel = obj
        self.task: Task = task
        self.hand: Hand = ctx.hand(hand)[0] if isinstance(hand, str) else hand
        self.settings = settings or ControlSettings()
        self.space: GraspSpace = ctx.grasp_space(self.obj, self.hand)[0]
        self.goals = [str(g) for g in task.goals]
        # the task's lattices, anchored at its start (vftwin/model/lattice.py): a re-plan
        # starts from the measured state snapped onto one of them, so the grid points the
        # goals were reached on stay reachable (a start 0.3 mm off every grid point the goal
        # regions fit would make every goal test miss)
        from vftwin.model.lattice import Lattice
        from vftwin.model.rules import DEFAULT_MODEL, load_model

        self.model = self.settings.model or str((plan or {}).get("model") or DEFAULT_MODEL)
        rolling = load_model(self.model).rules.rolling
        start0 = self.space.start_state(task.start)
        self.lattices = {r: Lattice(self.space, r, start0, rolling)
                         for r in self.settings.resolutions}
        self.memory = Memory()
        if plan is not None:
            # the predicted success of the success model installed now, not of the one the
            # plan was planned with: the value stop and refuse_riskier read it (vftwin/risk)
            from vftwin.risk.cost import reannotate

            plan = reannotate(self._plan_problem(), plan)
            self.memory.steps = list(plan.get("steps") or [])
            self.memory.expected = plan.get("start")

    @classmethod
    def from_plan(cls, plan: dict[str, Any], settings: ControlSettings | None = None,
                  context: Any = None) -> Controller:
        """The controller of a plan file's task, seeded with that plan (what the twin uses:
        the plan carries its object and hand, no catalog needed)."""
        obj = object_from_spec(plan["object_spec"], where="plan object_spec")
        hand = hand_from_spec(plan["hand_spec"], "plan hand_spec")
        st = plan["start"]["state"]
        start = StartGrasp(str(st["left_face"]), str(st["right_face"]),
                           tuple(float(x) for x in st["distal"]),  # type: ignore[arg-type]
                           float(st["d_left"]), float(st["d_right"]), float(st["z"]))
        name = str(plan.get("task") or f"{obj.name}/plan").split("/", 1)[-1]
        task = Task(obj.name, name, start, tuple(str(g) for g in plan["goals"]))
        if settings is None:
            # the plan's risk lambda for its re-plans too (vftwin/risk): the loop plans as
            # the plan it was given was planned
            risk = float((plan.get("totals") or {}).get("risk") or 0.0)
            settings = ControlSettings(
                resolutions=resolutions_for(float(plan.get("resolution") or RESOLUTION)),
                planner=dataclasses.replace(REPLANNING, risk=risk))
        s = settings
        return cls(task, hand, obj=obj, plan=plan, settings=s, context=context)

    # -- the loop -------------------------------------------------------------------------
    def next(self, measured: dict[str, Any] | MeasuredState) -> Decision:
        """The next step for `measured` (docs/formats.md, "Measured state")."""
        mem = self.memory
        m = as_measured(measured)
        est = estimate_state(self.obj, self.space, self.goals, m)
        rec: dict[str, Any] = {"executed": mem.executed, "measured": m.model_dump(mode="json"),
                               "estimate": est.record(), "replanned": False,
                               "deviation": None, "why_replan": None, "plan_cost": None,
                               "planning_time_s": 0.0}
        stop = self._stop_reason(est)
        if stop is None:
            dev, why = self._deviation(est)
            rec["deviation"] = dev
            correcting = any(d.get("correction") for d in mem.decisions)
            if (why is not None and dev is not None and self.settings.keep_harmless
                    and not correcting):
                # (in a correction a re-plan is the shortest way in; a shifted rest may keep
                # steps no longer needed: a finger already in its goal sliding on)
                harmless = self._harmless(dev)
                if harmless is not None:
                    rec["kept_plan"] = f"harmless: {harmless} ({why})"
                    why = None
            if (why is not None and dev is not None and self.settings.follow_plan
                    and mem.next_index < len(mem.steps) and not correcting):
                # mid-plan on the predicted faces: the plan's next step, as open loop; the
                # residual is corrected once the plan is spent (re-plans from where a slide
                # left the object drop more than the plan they replace: docs/risk.md)
                rec["kept_plan"] = f"following the plan on its faces ({why})"
                why = None
            if why is not None:
                rec["why_replan"] = why
                if mem.steps and mem.next_index >= len(mem.steps):
                    # the plan spent outside the goals: the correction starts (from here on
                    # each residual is re-planned, follow_plan no longer applies)
                    rec["correction"] = True
                left = self.settings.planning_budget_s - mem.planning_time_s
                nodes_left = self._nodes_left()
                if nodes_left is not None and nodes_left <= 0:
                    stop = (f"re-planning budget of {self.settings.planning_budget_nodes} "
                            "expansions spent")
                elif left <= 0:
                    stop = (f"re-planning budget of {self.settings.planning_budget_s:g} s "
                            "spent")
                else:
                    stop = self._replan(est, rec, left, on_plan_faces=dev is not None)
                if stop is not None and dev is not None and mem.next_index < len(mem.steps):
                    # the faces are the predicted ones and the current plan has steps left:
                    # it stays the best plan there is (recorded), rather than stopping
                    rec["kept_plan"] = stop
                    stop = None
        if stop is None and mem.next_index >= len(mem.steps):
            stop = ("the model has the measured state inside the goals (measured overlap "
                    f"left {est.overlap['left']:.3f}, right {est.overlap['right']:.3f})")
        if stop is None and self.settings.value_stop:
            stop = self._value_stop(est, rec)
        if stop is None and self.settings.correction_stall:
            stop = self._stalled(est)
        if stop is None and self.settings.stop_in_goal_slides:
            stop = self._in_goal_slide(est, rec)
        if stop is None and self.settings.correction_min_engagement > 0:
            stop = self._thin_slide(est, rec)
        if stop is not None:
            mem.done = True
            rec["action"], rec["reason"] = "stop", stop
            mem.decisions.append(rec)
            return Decision("stop", stop, None, rec)
        doc = mem.steps[mem.next_index]
        step = parse(PlanStep, {**doc, "index": mem.executed},
                     f"the controller's plan, step {mem.next_index}")
        mem.next_index += 1
        mem.executed += 1
        mem.cost_executed += float(doc.get("cost", 0.0))
        mem.expected = doc.get("after")
        rec["action"], rec["reason"] = "step", step.primitive
        rec["primitive"] = step.primitive
        mem.decisions.append(rec)
        return Decision("step", step.primitive, step, rec)

    def remaining_success(self) -> float:
        """The predicted success of the current plan's remaining steps (the product of their
        `predicted_success`; a step without one counts 1)."""
        mem = self.memory
        return steps_success(mem.steps[mem.next_index:])

    def _stalled(self, est: Estimate) -> str | None:
        """Stop a correction that makes no progress: once the plan given was spent outside
        the goals, when the last `correction_stall` steps executed did not raise the smaller
        measured goal overlap above what it was before them (slides that do not slide, a
        re-plan repeated: each step a chance to drop for nothing)."""
        k = self.settings.correction_stall
        mem = self.memory
        starts = [i for i, d in enumerate(mem.decisions) if d.get("correction")]
        if not starts or not est.overlap:
            return None
        steps = [d for d in mem.decisions[starts[0]:] if d.get("action") == "step"]
        if len(steps) < k:
            return None

        def held(d: dict[str, Any]) -> float:
            ov = (d.get("estimate") or {}).get("overlap") or {}
            return min(ov.values()) if ov else 0.0

        before = held(steps[-k])  # the overlap measured before the last k steps
        now = min(est.overlap.values())
        if now > before + STALL_GAIN:
            return None
        return (f"the correction stalled: {k} steps raised the measured overlap from "
                f"{before:.3f} to {now:.3f}")

    def _in_goal_slide(self, est: Estimate, rec: dict[str, Any]) -> str | None:
        """Stop a correction whose next step slides a finger already in its goal: a slide
        moves only its own finger's contact, so it gains nothing on the held overlap, and
        its risk (1 - p) x the overlap held is > 0 (docs/risk.md, "Closed loop")."""
        mem = self.memory
        if not est.overlap or not (rec.get("correction")
                                   or any(d.get("correction") for d in mem.decisions)):
            return None
        slide = mem.steps[mem.next_index].get("slide") or {}
        finger = slide.get("finger")
        v = est.overlap.get(str(finger))
        if v is None or v < self.settings.goal_overlap:
            return None
        rec["in_goal_slide"] = finger
        return (f"the correction's next step slides the {finger} finger, already in its goal "
                f"(measured overlap {v:.3f}): it cannot raise the overlap held "
                f"({min(est.overlap.values()):.3f}) and can drop the object")

    def _thin_slide(self, est: Estimate, rec: dict[str, Any]) -> str | None:
        """Stop a correction whose next slide engages the pads less than
        `correction_min_engagement` (the success model's `engagement` of the step from the
        estimate): the other pad holds the object through that patch while this one slides,
        and such slides fail more often than the model predicts (docs/risk.md)."""
        mem = self.memory
        if est.state is None or not (rec.get("correction")
                                     or any(d.get("correction") for d in mem.decisions)):
            return None
        doc = mem.steps[mem.next_index]
        if not doc.get("slide"):
            return None
        from vftwin.risk.features import step_features

        st = doc["after"]["state"]
        try:
            gid = self.space.grasp_id(str(st["left_face"]), np.asarray(st["distal"], dtype=float))
        except (KeyError, ValueError, InputError, InfeasibleError):
            return None
        after = GraspState(gid, float(st["d_left"]), float(st["d_right"]), float(st["z"]))
        e = step_features(self._plan_problem(), est.state, after)["engagement"]
        lim = self.settings.correction_min_engagement
        if e >= lim:
            return None
        rec["thin_slide"] = round(e, 6)
        return (f"the correction's next step slides the {doc['slide'].get('finger')} finger "
                f"with pad engagement {e:.2f} (< {lim:.2f}): the other pad may not hold the "
                f"object; stopping keeps the overlap held ({min(est.overlap.values() or [0]):.3f})")

    def _value_stop(self, est: Estimate, rec: dict[str, Any]) -> str | None:
        """Stop when going on is worth less than stopping: the remaining steps hold the
        object with p (their predicted success) and end in the goals (worth 1), stopping
        keeps the smaller measured goal overlap v for sure; stop when p < v."""
        if not est.overlap:
            return None
        v = min(est.overlap.values())
        p = self.remaining_success()
        rec["remaining_success"] = round(p, 6)
        if p >= v:
            return None
        rec["value_stop"] = True
        left = len(self.memory.steps) - self.memory.next_index
        return (f"stopping holds more: the remaining {left} steps hold with p {p:.3f}, "
                f"below the measured overlap {v:.3f} already held")

    def _shifted(self, rest: list[dict[str, Any]], dev: dict[str, Any]
                 ) -> list[GraspState] | None:
        """The after states of plan steps `rest` (all on the expected faces) shifted by the
        residual `dev` (d_left, d_right, z), or None when one leaves the hand's d range, has
        finger angles the hand does not reach, or is on other faces or another grasp."""
        mem = self.memory
        faces = (str(mem.expected["state"]["left_face"]),  # type: ignore[index]
                 str(mem.expected["state"]["right_face"]))  # type: ignore[index]
        problem = self._plan_problem()
        shifted = []
        for d in rest:
            st = d["after"]["state"]
            if (str(st["left_face"]), str(st["right_face"])) != faces:
                return None
            try:
                gid = self.space.grasp_id(str(st["left_face"]),
                                          np.asarray(st["distal"], dtype=float))
            except (KeyError, ValueError, InputError, InfeasibleError):
                return None
            s = GraspState(gid, float(st["d_left"]) + dev["d_left_m"],
                           float(st["d_right"]) + dev["d_right_m"], float(st["z"]) + dev["z_m"])
            if not (self.hand.d_min <= min(s.d_left, s.d_right)
                    and max(s.d_left, s.d_right) <= self.hand.d_max):
                return None
            shifted.append(s)
        if any(problem.angles(s) is None for s in shifted) or len({s.grasp for s in shifted}) > 1:
            return None
        return shifted

    def _harmless(self, dev: dict[str, Any]) -> str | None:
        """Why the residual `dev` (faces the predicted ones) does not need a re-plan, or None:
        the rest of the plan keeps its grasp (slides and moves only: relative motions that
        carry the residual along), every state of it shifted by the residual stays inside
        the hand's d range with finger angles the hand reaches, and its last one is still
        in the goals."""
        mem = self.memory
        rest = mem.steps[mem.next_index:]
        if not rest or dev.get("angle_rad", 0.0) > self.settings.angle_rad:
            return None
        shifted = self._shifted(rest, dev)
        if shifted is None:
            return None
        problem = self._plan_problem()
        ov = problem.overlaps(shifted[-1])
        if not ov or min(ov.values()) < self.settings.goal_overlap:
            return None
        return (f"the rest of the plan shifted by it ends in the goals (overlap "
                f"{min(ov.values()):.3f})")

    def _plan_problem(self) -> Any:
        """The task's problem at the plan's resolution (its contacts, goals and finger
        angles: what `_harmless` asks of shifted states), built once."""
        p = getattr(self, "_problem0", None)
        if p is None:
            from vftwin.planner.problem import build_problem

            p = self._problem0 = build_problem(self.obj, self.task, self.hand,
                                               resolution=self.settings.resolutions[0],
                                               model=self.model, context=self.context)
        return p

    def _stop_reason(self, est: Estimate) -> str | None:
        lim = self.settings.goal_overlap
        if est.overlap and all(v >= lim for v in est.overlap.values()):
            return (f"goal reached: measured overlap left {est.overlap['left']:.3f}, "
                    f"right {est.overlap['right']:.3f}")
        if est.state is None:
            return f"no state to plan from: {est.why}"
        if self.memory.executed >= self.settings.max_steps:
            return f"step budget of {self.settings.max_steps} primitives spent"
        return None

    def _deviation(self, est: Estimate) -> tuple[dict[str, Any] | None, str | None]:
        """How far the estimate is from the plan's prediction, and why that asks for a
        re-plan (None: keep the plan)."""
        exp = self.memory.expected
        if exp is None or not self.memory.steps:
            return None, "no plan yet"
        if self.memory.next_index >= len(self.memory.steps):
            return None, "the plan is spent and the measured contacts are not in the goals"
        s, st = est.start, exp["state"]
        assert s is not None
        if (s.left_face, s.right_face) != (str(st["left_face"]), str(st["right_face"])):
            return None, (f"faces {s.left_face}/{s.right_face} measured, "
                          f"{st['left_face']}/{st['right_face']} predicted")
        a, b = np.asarray(s.distal), np.asarray(st["distal"], dtype=float)
        ang = float(math.acos(max(-1.0, min(1.0, float(a @ b / np.linalg.norm(b))))))
        dev = {"d_left_m": s.d_left - float(st["d_left"]),
               "d_right_m": s.d_right - float(st["d_right"]), "z_m": s.z - float(st["z"]),
               "angle_rad": ang}
        dev = {k: round(v, 9) for k, v in dev.items()}
        pos = max(abs(dev["d_left_m"]), abs(dev["d_right_m"]), abs(dev["z_m"]))
        if pos > self.settings.position_m:
            return dev, f"{pos * 1e3:.2f} mm off the plan (threshold " \
                        f"{self.settings.position_m * 1e3:.2f} mm)"
        if ang > self.settings.angle_rad:
            return dev, f"{math.degrees(ang):.2f} deg off the plan (threshold " \
                        f"{math.degrees(self.settings.angle_rad):.2f} deg)"
        return dev, None

    def _nodes_left(self) -> int | None:
        """Search expansions the run's re-planning budget has left (None: no such budget)."""
        total = self.settings.planning_budget_nodes
        return None if total is None else total - self.memory.planning_nodes

    def _replan(self, est: Estimate, rec: dict[str, Any], budget_s: float,
                on_plan_faces: bool = False) -> str | None:
        """Plan from the estimate within `budget_s` seconds in all; the new plan replaces the
        current one, unless it is riskier than the current plan's rest (`refuse_riskier`,
        `on_plan_faces`: the measured faces the predicted ones) or makes no progress. A
        reason to stop when no resolution finds a plan reaching the goals."""
        cfg, mem = self.settings, self.memory
        assert est.state is not None
        t0 = time.perf_counter()
        why, attempts = "", []
        doc = None
        spent = mem.next_index >= len(mem.steps) and bool(mem.steps)
        tol = cfg.final_position_m if spent else cfg.position_m
        for start_est, turned in self._starts(est):
            if turned is not None:
                rec["face_snap_deg"] = round(math.degrees(turned), 3)
            doc, why = self._search(start_est, tol, t0, budget_s, attempts, why)
            if doc is not None:
                break
        dt = time.perf_counter() - t0
        mem.planning_time_s += dt
        mem.replans += 1
        rec.update({"replanned": True, "planning_time_s": round(dt, 6), "attempts": attempts})
        if doc is None:
            return f"re-plan found no plan ({why})"
        rec["plan_cost"] = doc["totals"]["cost"]
        rec["plan_steps"] = len(doc["steps"])
        last = mem.decisions[-1] if mem.decisions else None
        stalled = (last is not None and last.get("replanned") and mem.last_replan_cost is not None
                   and float(doc["totals"]["cost"]) >= mem.last_replan_cost - 1e-9
                   and mem.next_index < len(mem.steps))
        if stalled:
            # the step the last re-plan chose made no progress (a slide that did not slide):
            # planning again from here gives the same plan; follow the current one instead
            rec["kept_plan"] = "no progress since the last re-plan"
            return None
        p_new = steps_success(doc["steps"])
        rec["replan_success"] = round(p_new, 6)
        if cfg.refuse_riskier and on_plan_faces and mem.next_index < len(mem.steps):
            p_cont = self.remaining_success()
            if p_new < p_cont:
                # the current plan's rest holds more often than the re-plan: follow it, as
                # open loop would (the residual is corrected once the plan is spent)
                rec["kept_plan"] = (f"riskier re-plan: it holds with p {p_new:.3f}, the rest "
                                    f"of the current plan with {p_cont:.3f}")
                return None
        mem.last_replan_cost = float(doc["totals"]["cost"])
        mem.steps, mem.next_index, mem.expected = doc["steps"], 0, doc["start"]
        return None

    def _starts(self, est: Estimate) -> list[tuple[Estimate, float | None]]:
        """Where a re-plan starts, in turn: the estimate; then, when its distal is none of
        the face's own directions (an edge's, or across one) but one is within
        `face_snap_rad`, that direction (with the angle turned, rad)."""
        out: list[tuple[Estimate, float | None]] = [(est, None)]
        s = est.state
        if s is None or self.settings.face_snap_rad <= 0:
            return out
        g = self.space.grasps[s.grasp]
        fl = self.obj.faces[g.left_face]
        u = face_direction(fl.normal, fl.vertices, g.distal, self.settings.face_snap_rad)
        if u is g.distal:
            return out
        try:
            state = self.space.start_state(StartGrasp(
                g.left_face, g.right_face, (float(u[0]), float(u[1]), float(u[2])),
                s.d_left, s.d_right, s.z))
        except InfeasibleError:
            return out
        if state.grasp == s.grasp:
            return out
        angle = math.acos(max(-1.0, min(1.0, float(u @ g.distal))))
        return [*out, (dataclasses.replace(est, state=state), angle)]

    def _search(self, est: Estimate, tol: float, t0: float, budget_s: float,
                attempts: list[dict[str, Any]], why: str) -> tuple[dict[str, Any] | None, str]:
        """The resolutions of `_resolutions_for` in turn from `est`: the first plan found
        (a plan document), or None and why not; every attempt appended to `attempts`."""
        from vftwin.planner.api import solve
        from vftwin.planner.grouping import regroup_slides
        from vftwin.planner.planfile import build_plan
        from vftwin.planner.problem import build_problem

        cfg = self.settings
        ps = cfg.planner
        assert est.state is not None
        for res in self._resolutions_for(est, tol):
            t_try = time.perf_counter()
            left = budget_s - (t_try - t0)
            nodes_left = self._nodes_left()
            if left <= 0 or (nodes_left is not None and nodes_left <= 0):
                return None, why or "the re-planning budget ran out"
            held = self._in_range(est.state, res)
            snapped, snap = self.lattices[res].snap(held)
            clamp = max(abs(held.d_left - est.state.d_left), abs(held.d_right - est.state.d_right))
            g = self.space.grasps[snapped.grasp]
            start = StartGrasp(g.left_face, g.right_face, tuple(float(x) for x in g.distal),
                               snapped.d_left, snapped.d_right, snapped.z)  # type: ignore[arg-type]
            task = Task(self.task.object, self.task.name, start, self.task.goals)
            try:
                problem = build_problem(self.obj, task, self.hand, resolution=res,
                                        model=self.model, context=self.context)
                problem.start_chain = self._last_chain(problem)
                problem.start_measured = True  # where the object is: no pad-height rule
                if ps.risk:  # the risk cost lambda * -log p_success per step (vftwin/risk)
                    from vftwin.risk.cost import risk_cost

                    problem.step_cost = risk_cost(problem, ps.risk)
                budget = min((n for n in (ps.node_budget, nodes_left) if n is not None),
                             default=None)
                r = solve(problem, strategy=ps.strategy, heuristic=ps.heuristic,
                          weight=ps.effective_weight, time_limit=min(cfg.time_limit_s, left),
                          node_budget=budget, started=t_try)
                self.memory.planning_nodes += int(r.stats.get("expanded", 0))
            except InfeasibleError as e:
                attempts.append({"resolution": res, "status": "infeasible"})
                return None, f"the measured state is not a feasible start: {e}"
            except PluginError as e:
                # a plugin (the heuristic, as a rule) passed the attempt's time limit: no plan
                # from this attempt; the caller keeps the current plan where it can
                attempts.append({"resolution": res, "status": "plugin error"})
                return None, f"no plan at {res * 1e3:g} mm: {e}"
            attempts.append({"resolution": res, "snap_m": round(snap.size, 9), "status": r.status,
                             "steps": len(r.actions)})
            if clamp > 0:  # a pad measured past the hand's d range was planned from its limit
                attempts[-1]["clamp_m"] = round(clamp, 9)
            if r.status == "solved" and not r.actions and res != cfg.resolutions[-1]:
                # the snap put the start inside the goals, the measurement is not: finer
                attempts[-1]["status"] = "solved by the snap alone: finer"
                continue
            if r.status == "solved":
                if cfg.group_slides:
                    acts, sts = regroup_slides(problem, r.actions, r.states,
                                               first=self._last_slide_finger())
                    r = dataclasses.replace(r, actions=acts, states=sts)
                plan = build_plan(problem, r, strategy=ps.strategy, heuristic=ps.heuristic,
                                  weight=ps.effective_weight)
                from vftwin.risk.cost import annotate  # each step's predicted success

                plan = annotate(problem, plan, ps.risk)
                return plan.to_json(), why  # the controller's memory holds documents
            why = f"no plan at {res * 1e3:g} mm: {r.message or r.status}"
        return None, why

    def _last_chain(self, problem: Any) -> str | None:
        """The pad the step just executed left the object flat on (a slide's high pad, a
        rotation's position pad), or None (no step yet, or one without such a pad): where a
        re-plan's first slide starts from (the slide_chain_switch constraint)."""
        from vftwin.plugins_builtin.physics import chain_of

        mem = self.memory
        if mem.next_index <= 0 or mem.next_index > len(mem.steps):
            return None
        return chain_of(problem, mem.steps[mem.next_index - 1].get("primitive"))

    def _last_slide_finger(self) -> str | None:
        """The finger of the step just executed when it was a slide (its chain still holds
        the object), else None."""
        mem = self.memory
        if mem.next_index <= 0 or mem.next_index > len(mem.steps):
            return None
        slide = mem.steps[mem.next_index - 1].get("slide") or {}
        finger = slide.get("finger")
        return finger if finger in ("left", "right") else None

    def _in_range(self, s: GraspState, res: float) -> GraspState:
        """`s` with d_left and d_right kept inside the hand's range by at least half a grid
        step, so the snap cannot push them out: a pad measured a fraction of a millimetre
        past its limit is at its limit, not an infeasible start."""
        lo, hi = self.hand.d_min + res / 2, self.hand.d_max - res / 2

        def clamp(d: float) -> float:
            return d if lo <= d <= hi or lo > hi else min(max(d, lo), hi)

        return GraspState(s.grasp, clamp(s.d_left), clamp(s.d_right), s.z)

    def _resolutions_for(self, est: Estimate, tol: float) -> list[float]:
        """The resolutions to re-plan at, in turn: from the coarsest whose lattice snaps the
        estimate by no more than `tol` (a coarser grid would plan from where the object is
        not), then the finer ones; the finest always. Mid-plan `tol` is the position
        threshold (the plan's own grid, as a rule); once the plan is spent outside the
        goals, `final_position_m`: the fine correction."""
        assert est.state is not None
        res = list(self.settings.resolutions)
        for i, r in enumerate(res):
            if self.lattices[r].snap(est.state)[1].size <= tol:
                return res[i:]
        return res[-1:]

    # -- what is recorded -----------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        mem = self.memory
        return {
            "settings": self.settings.record(),
            "replans": mem.replans,
            "executed_steps": mem.executed,
            "planning_time_s": round(mem.planning_time_s, 6),
            "planning_nodes": mem.planning_nodes,
            "cost_executed": round(mem.cost_executed, 9),
            "stop_reason": mem.decisions[-1]["reason"] if mem.done and mem.decisions else None,
            "decisions": mem.decisions,
        }

    def save_memory(self, path: Path) -> None:
        """Write the memory file atomically (a reader sees the old file or the new one)."""
        from vftwin.storage import atomic_write_json

        try:
            atomic_write_json(path, {"schema": MEMORY_SCHEMA, "task": self.task.id,
                                     **asdict(self.memory)})
        except OSError as e:
            raise InputError(f"cannot write the controller memory: {e.strerror or e}",
                             str(path)) from None

    def load_memory(self, path: Path) -> None:
        """Read a memory file written by `save_memory`: its schema (vftwin/schemas/memory.py),
        its consistency, and its faces against this controller's object; InputError in one
        line naming the file and the field otherwise (the controller's memory unchanged)."""
        from vftwin.storage import read_json

        where = str(path)
        doc = read_json(path, "controller memory")
        if not isinstance(doc, dict) or doc.get("schema") != MEMORY_SCHEMA:
            raise InputError(f"not a controller memory file (schema {MEMORY_SCHEMA})", where)
        if doc.get("task") != self.task.id:
            raise InputError(f"memory is for task {doc.get('task')!r}, not {self.task.id!r}",
                             where)
        if _depth(doc, MEMORY_MAX_DEPTH) > MEMORY_MAX_DEPTH:
            raise InputError(f"nested deeper than {MEMORY_MAX_DEPTH} levels", where)
        rec = parse(ControllerMemory, doc, where)
        why = check_memory(rec, doc)
        if why is None:
            why = self._memory_faces(rec)
        if why is not None:
            raise InputError(why, where)
        self.memory = Memory(**{k: doc[k] for k in Memory.__dataclass_fields__ if k in doc})

    def _memory_faces(self, rec: ControllerMemory) -> str | None:
        """What is wrong with the first of a memory's predictions (`expected`, the steps'
        `after`) that no grasp of this object has: a face it does not have, pads on faces
        that are not opposite, a distal direction that is not one."""
        snaps = [("expected", rec.expected)] + [(f"steps.{i}.after", s.after)
                                                for i, s in enumerate(rec.steps)]
        for path, snap in snaps:
            if snap is None:
                continue
            for k in ("left_face", "right_face"):
                fid = getattr(snap.state, k)
                if fid not in self.obj.faces:
                    return f"{path}.state.{k}: {fid!r} is not a face of {self.obj.name}"
            left, right = snap.state.left_face, snap.state.right_face
            if self.space.opposite(left) != right:
                return (f"{path}.state: faces {left} and {right} of {self.obj.name} are not "
                        "opposite (no grasp)")
            norm = math.sqrt(sum(x * x for x in snap.state.distal))
            if abs(norm - 1.0) > DISTAL_TOL:
                return f"{path}.state.distal: not a unit vector (length {norm:.6g})"
        return None


def _depth(v: Any, limit: int) -> int:
    """Nesting depth of a JSON value, counted up to `limit` + 1 (no recursion)."""
    deepest, stack = 0, [(v, 0)]
    while stack:
        x, d = stack.pop()
        if isinstance(x, (dict, list)):
            d += 1
            if d > limit:
                return d
            deepest = max(deepest, d)
            stack.extend((y, d) for y in (x.values() if isinstance(x, dict) else x))
    return deepest


@contextmanager
def memory_lock(path: Path, timeout_s: float = LOCK_TIMEOUT_S) -> Iterator[None]:
    """Hold an exclusive lock on the memory file `path` (an flock on the sidecar
    `PATH.lock`, which stays: removing it would race with a waiting caller) for a whole
    load -> decide -> save; another caller waits up to `timeout_s`, then gets InputError."""
    if path.is_dir():  # refused before a lock file is made beside it
        raise InputError("the controller memory must be a file, not a folder: name a file, "
                         f"e.g. {path / 'memory.json'}", str(path))
    lock = path.with_name(path.name + ".lock")
    try:
        lock.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o666)
    except OSError as e:
        raise InputError(f"cannot lock the controller memory: {e.strerror or e}",
                         str(lock)) from None
    try:
        flock_waiting(fd, timeout_s, f"another `vftwin next` has held this memory file for "
                      f"{timeout_s:g} s", str(path), LOCK_POLL_S)
        yield
    finally:
        os.close(fd)  # releases the lock


