"""What the twin did with one sample: success or the failure's kind, from the trial result's
measured fields and events only (`vftwin.twin.trial.run_trial`'s result).

Kinds, checked in this order:
- `twin_error`: the primitive's executor raised (e.g. a pivot that finds no contact left);
- `no_start_grasp`: the start grasp was not established (a pad lost, or a pad on another
  face than the plan's start, before the primitive ran);
- `slid_out`: a pad lost the object after it moved toward the fingertips by more than
  `SLID_OUT_M` in the hand (it slid out of the pads), `drop` otherwise;
- `no_roll` (rotations): the object turned in the hand by less than `NO_ROLL_FRACTION` of the
  turn the plan predicts there (between its start and after snapshots, each with its finger
  angles: the object turns relative to the palm by the exterior angle plus the fingers'
  swing, which for fingers that swing far is much less than the exterior angle);
- `joint_limit`: an event says a finger stopped at its joint limit, or a finger ends within
  `LIMIT_TOL_RAD` of the model's joint limit;
- `off_target`: held, but a face, a finger's d, z or the orientation is off by more than
  the tolerances, or a slide or move carried its contact less than `SHORT_FRACTION` of its
  planned step (the sliding finger's d, or z; measured from the start's landing errors to
  the step's, so a slide that did not slide is no success however small its step).
A success records its landing errors: d (the worse finger) and z in mm, orientation in deg.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

SLID_OUT_M = 0.01
NO_ROLL_FRACTION = 0.3
LIMIT_TOL_RAD = 2e-3
SHORT_FRACTION = 0.5
KINDS = ("twin_error", "no_start_grasp", "drop", "slid_out", "no_roll", "joint_limit", "off_target")


@dataclass(frozen=True)
class Tolerances:
    d_mm: float = 5.0  # one slide step at the default resolution
    z_mm: float = 5.0
    deg: float = 10.0

    def record(self) -> dict[str, float]:
        return {"d_mm": self.d_mm, "z_mm": self.z_mm, "deg": self.deg}


def _angle_deg(Ra: Any, Rb: Any) -> float:
    a, b = np.asarray(Ra, dtype=float), np.asarray(Rb, dtype=float)
    c = (np.trace(a.T @ b) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def landing_errors(step: dict[str, Any]) -> dict[str, float | None]:
    """|d| of the worse finger and |z| in mm, orientation error in deg, of a step record
    whose faces match (None where a face does not)."""
    f = step["fingers"]
    ds = [f[s]["d_error_mm"] for s in ("left", "right")]
    z = f["left"]["z_error_mm"]
    return {"d_mm": None if any(d is None for d in ds) else max(abs(d) for d in ds),
            "z_mm": None if z is None else abs(z),
            "deg": float(step["rotation_error_deg"])}


def predicted_turn_deg(plan: dict[str, Any]) -> float:
    """The object's turn in the hand frame (deg) that a one-step plan predicts: its start
    snapshot against its step's after snapshot, the object flat on the pad the model has it
    on (vftwin.twin.measure.compare's predicted orientation)."""
    from vftwin.model.hand import hand_from_spec
    from vftwin.model.objects import object_from_spec
    from vftwin.schemas.plan import PlanStep, Snapshot
    from vftwin.twin.grasp_frames import object_in_hand, snapshot_chain
    from vftwin.twin.measure import model_align

    obj = object_from_spec(plan["object_spec"])
    hand = hand_from_spec(plan["hand_spec"])
    step = PlanStep.model_validate(plan["steps"][0])
    start = Snapshot.model_validate(plan["start"])
    R0 = object_in_hand(obj, start, hand, align=snapshot_chain(obj, start, hand)).R
    R1 = object_in_hand(obj, step.after, hand, align=model_align(step)).R
    return _angle_deg(R0, R1)


def stopped_short(result: dict[str, Any], plan: dict[str, Any]) -> str | None:
    """Why a slide or move counts as not done (it carried its contact less than
    SHORT_FRACTION of the planned change), or None: done, not a slide or move, or not
    measurable (a face off, a hand-made plan without snapshots)."""
    pstep, start = plan["steps"][0], plan.get("start")
    slide, arm = pstep.get("slide"), pstep.get("arm") or {}
    if slide:
        key, side, err = f"d_{slide['finger']}", slide["finger"], "d_error_mm"
    elif arm.get("motion") == "translate":
        key, side, err = "z", "left", "z_error_mm"
    else:
        return None
    after = (pstep.get("after") or {}).get("state")
    if not start or not after or not result["steps"]:
        return None
    want = (float(after[key]) - float(start["state"][key])) * 1e3
    e0 = result["start"]["fingers"][side].get(err)
    e1 = result["steps"][0]["fingers"][side].get(err)
    if e0 is None or e1 is None or abs(want) < 1e-6:
        return None
    moved = want + float(e1) - float(e0)
    if moved / want >= SHORT_FRACTION:
        return None
    what = "slide" if slide else "move"
    return f"the {what} carried {key} {moved:.1f} of its {want:.1f} mm"


def _at_limit(measured: dict[str, Any], hand_spec: dict[str, Any]) -> bool:
    th = {s: measured["fingers"][s].get("theta") for s in ("left", "right")}
    return ((th["left"] is not None
             and abs(th["left"] - float(hand_spec["theta_left_max"])) < LIMIT_TOL_RAD)
            or (th["right"] is not None
                and abs(th["right"] - float(hand_spec["theta_right_min"])) < LIMIT_TOL_RAD))


def classify(result: dict[str, Any], plan: dict[str, Any], tol: Tolerances | None = None
             ) -> dict[str, Any]:
    """{"twin": "success" | "failure", "kind": None | one of KINDS, "errors": landing errors,
    "turned_deg": measured turn of the object in the hand, "why": one line}."""
    tol = tol or Tolerances()
    out: dict[str, Any] = {"twin": "failure", "kind": None, "errors": None,
                           "turned_deg": None, "why": ""}
    if "error" in result:
        return {**out, "kind": "twin_error", "why": str(result["error"])}
    start = result["start"]
    if result["dropped"] and result["drop_step"] == -1:
        return {**out, "kind": "no_start_grasp", "why": str(result["drop_reason"])}
    if not start["face_match"]:
        faces = {s: start["fingers"][s]["measured_face"] for s in ("left", "right")}
        return {**out, "kind": "no_start_grasp",
                "why": f"the start grasp has the pads on faces {faces['left']}/{faces['right']}"}
    if not result["steps"]:
        return {**out, "kind": "no_start_grasp", "why": "the primitive did not run"}
    step = result["steps"][0]
    R0 = start["measured"]["object_in_hand"]["R"]
    R1 = step["measured"]["object_in_hand"]["R"]
    out["turned_deg"] = round(_angle_deg(R0, R1), 3)
    if result["dropped"]:
        y0 = float(start["measured"]["object_in_hand"]["position"][1])
        y1 = float(step["measured"]["object_in_hand"]["position"][1])
        kind = "slid_out" if y1 - y0 > SLID_OUT_M else "drop"
        return {**out, "kind": kind, "why": f"{result['drop_reason']} (object moved "
                f"{(y1 - y0) * 1e3:.1f} mm toward the fingertips)"}
    pstep = plan["steps"][0]
    errs = landing_errors(step) if step["face_match"] else None
    out["errors"] = errs
    rot = pstep.get("rotation")
    if rot and abs(float(rot.get("angle", 0.0))) > 0:
        want = (predicted_turn_deg(plan) if "object_spec" in plan  # hand-made: the angle
                else abs(float(np.degrees(float(rot["angle"])))))
        if out["turned_deg"] < NO_ROLL_FRACTION * want:
            return {**out, "kind": "no_roll", "why": f"turned {out['turned_deg']:.1f} of "
                    f"{want:.1f} deg"}
    ok = (errs is not None and errs["d_mm"] is not None and errs["z_mm"] is not None
          and errs["d_mm"] <= tol.d_mm and errs["z_mm"] <= tol.z_mm and errs["deg"] <= tol.deg)
    short = stopped_short(result, plan) if ok else None
    if ok and short is None:
        return {**out, "twin": "success", "why": "landed within the tolerances"}
    limit_event = any("joint limit" in e for e in result.get("events", []))
    if limit_event or _at_limit(step["measured"], plan["hand_spec"]):
        return {**out, "kind": "joint_limit", "why": "a finger stopped at its joint limit"}
    if short is not None:
        why = short
    elif errs is None:
        faces = {s: step["fingers"][s]["measured_face"] for s in ("left", "right")}
        why = f"pads on faces {faces['left']}/{faces['right']}, planned " + "/".join(
            str(step["fingers"][s]["predicted_face"]) for s in ("left", "right"))
    else:
        why = (f"d off {errs['d_mm']} mm, z off {errs['z_mm']} mm, orientation off "
               f"{errs['deg']} deg")
    return {**out, "kind": "off_target", "why": why}
