"""Small hand-written plan files (vftwin-plan/1) for the twin's tests, independent of the planner.

Finger angles come from docs/model.md's closed-chain equations; contact polygons are the pad
rectangle intersected with the face, as the model defines them.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import numpy as np
from shapely.geometry import Polygon

from vftwin.model.objects import ObjectModel, object_from_spec
from vftwin.twin.params import TwinParams

ROOT = Path(__file__).resolve().parents[2]
HAND = json.loads((ROOT / "vftwin/data/hands/reference.json").read_text())
SLIDES = {
    "slide_left_up": ("low", "high", "right", "left", "d_left", +1),
    "slide_left_down": ("low", "high", "left", "right", "d_left", -1),
    "slide_right_down": ("high", "low", "right", "left", "d_right", -1),
    "slide_right_up": ("high", "low", "left", "right", "d_right", +1),
}


def uncalibrated_params() -> dict[str, Any]:
    """The twin parameters of the hand before calibration (reference-uncalibrated.json: pad
    friction 1.0 / 0.05, dual-surface pads of 800 N/m): the tests that pin the twin's outcomes
    measured with those values keep testing the same physics."""
    spec = json.loads((ROOT / "vftwin/data/hands/reference-uncalibrated.json").read_text())
    rec = TwinParams.from_dict(0, spec, None).record()
    return {k: rec[k] for k in ("pad_mu_high", "pad_mu_low", "pad_model", "pad_stiffness")}


def load_spec(name: str) -> dict[str, Any]:
    return json.loads((ROOT / "objects" / name / "object.json").read_text())


def solve_angles(d_l: float, d_r: float, w: float, fixed: str = "left") -> tuple[float, float]:
    fw, wp = HAND["finger_width"], HAND["palm_width"]

    def f(t: np.ndarray) -> np.ndarray:
        t1, t2 = t
        tw = t1 if fixed == "left" else t2
        return np.array([
            fw * np.sin(t1) + fw * np.sin(t2) + d_l * np.cos(t1) + w * np.sin(tw) - wp
            - d_r * np.cos(t2),
            -fw * np.cos(t1) - fw * np.cos(t2) + d_l * np.sin(t1) - w * np.cos(tw)
            - d_r * np.sin(t2),
        ])

    t = np.array([1.6, 1.55])
    for _ in range(60):
        r = f(t)
        jac = np.zeros((2, 2))
        for k in range(2):
            dt = np.zeros(2)
            dt[k] = 1e-7
            jac[:, k] = (f(t + dt) - r) / 1e-7
        t = t - np.linalg.solve(jac, r)
    assert np.abs(f(t)).max() < 1e-10
    return float(t[0]), float(t[1])


def contact_polygon(obj: ObjectModel, face: str, distal: np.ndarray, hn: np.ndarray,
                    d: float, z: float) -> Polygon:
    f = obj.faces[face]
    s_min = float((f.vertices @ distal).min())
    lf, hf = HAND["finger_length"], HAND["pad_height"]
    c = f.centroid
    corners = []
    for s, h in ((-d, z - hf / 2), (lf - d, z - hf / 2), (lf - d, z + hf / 2), (-d, z + hf / 2)):
        p = c + (s_min + s - float(c @ distal)) * distal + h * hn
        corners.append(p)
    rect = Polygon(f.to_2d(np.array(corners))).convex_hull
    return rect.intersection(f.polygon)


def snapshot(obj: ObjectModel, st: dict[str, Any], goals: list[str], fixed: str = "left"
             ) -> dict[str, Any]:
    lf, rf = st["left_face"], st["right_face"]
    distal = np.asarray(st["distal"], float)
    n = obj.faces[lf].normal
    hn = np.cross(distal, n)
    width = float(obj.faces[lf].centroid @ n - obj.faces[rf].centroid @ n)
    width = abs(width)
    t1, t2 = solve_angles(st["d_left"], st["d_right"], width, fixed)
    contact, overlap = {}, {}
    for side, face, d in (("left", lf, st["d_left"]), ("right", rf, st["d_right"])):
        poly = contact_polygon(obj, face, distal, hn, d, st["z"])
        contact[side] = {"face": face, "polygon": [list(p) for p in poly.exterior.coords[:-1]],
                         "area": poly.area}
        best = 0.0
        for g in goals:
            reg = obj.regions[g]
            if reg.face == face and poly.area > 0:
                best = max(best, poly.intersection(reg.polygon).area / poly.area)
        overlap[side] = best
    state = dict(st, hand_normal=hn.tolist(), width=width)
    return {"state": state, "finger_angles": {"left": t1, "right": t2}, "contact": contact,
            "overlap": overlap}


def make_plan(object_name: str, task: str, primitives: list[str], res: float = 0.005
              ) -> dict[str, Any]:
    spec = load_spec(object_name)
    obj = object_from_spec(spec)
    t = spec["tasks"][task]
    goals = list(t["goals"])
    st = dict(t["start"])
    st["distal"] = [float(x) for x in st["distal"]]
    start = snapshot(obj, st, goals)
    steps = []
    cur = copy.deepcopy(st)
    for i, prim in enumerate(primitives):
        nxt = copy.deepcopy(cur)
        if prim in SLIDES:
            lp, rp, pos, tq, key, sgn = SLIDES[prim]
            nxt[key] += sgn * res
            fixed = "right" if key == "d_left" else "left"
            snap = snapshot(obj, nxt, goals, fixed)
            pads = {"left": lp, "right": rp}
            control = {pos: "position", tq: "torque"}
            arm: dict[str, Any] = {"motion": "none"}
        elif prim in ("move_up", "move_down"):
            nxt["z"] += res if prim == "move_up" else -res
            snap = snapshot(obj, nxt, goals)
            pads = {"left": "low", "right": "low"}
            control = {"left": "position", "right": "position"}
            arm = {"motion": "translate", "direction": "hand_normal",
                   "distance": res if prim == "move_up" else -res}
        else:
            raise ValueError(prim)
        steps.append({"index": i, "primitive": prim, "cost": 1, "pads": pads,
                      "control": control, "finger_angles": snap["finger_angles"], "arm": arm,
                      "after": snap})
        cur = nxt
    return {"schema": "vftwin-plan/1", "object": object_name, "task": f"{object_name}/{task}",
            "hand": "reference", "resolution": res, "status": "solved", "object_spec": spec,
            "hand_spec": HAND, "goals": goals, "start": start, "steps": steps,
            "totals": {"steps": len(steps)}}
