"""Measure what happens during the twin's pivots (issue 9): the atlas's model-feasible pivot
samples of an object, each run in the twin with a probe on every tick, summarised per stage of
the pivot (lift and tilt with the pads high; the arc with the pads low): the pads' normal
forces against the move grip, where the object's weight goes (table, pads), how far the
object moves along the pads (toward the fingertips: +), and the outcome.

    python tools/pivot_probe.py OBJECT [--budget 4] [--seed 0] [--params NAME=VALUE ...]
        [--family pivot] [--json]
"""

from __future__ import annotations

import argparse
import json
import random
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as pb

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from vftwin.errors import VftwinError  # noqa: E402

SAMPLE_EVERY = 6  # ticks between probe samples


class Probe:
    """A `run_trial` recorder that samples contact forces and the object's pose in the hand."""

    def __init__(self) -> None:
        self.rows: list[dict[str, Any]] = []
        self.step = (0, 0, "")

    def chain(self, other: Any) -> Any:
        def both(i: int, n: int, what: str) -> None:
            self.step = (i, n, what)
            if other is not None:
                other(i, n, what)
        return both

    def attach(self, world: Any) -> None:
        world.on_tick.append(self._tick)

    def finish(self, world: Any, rec: Any, last: Any) -> None:
        return None

    def _tick(self, w: Any) -> None:
        if w.ticks % SAMPLE_EVERY:
            return
        row: dict[str, Any] = {"t": w.time_s, "step": self.step[0], "pads": dict(w.pad_state)}
        up = np.array([0.0, 0.0, 1.0])
        for side in ("left", "right"):
            cts = w.contacts(side)
            row[f"N_{side}"] = sum(f for _, _, f in cts)
            # vertical push of the pad on the object (normal part; friction below)
            row[f"Nz_{side}"] = sum(f * float(-n @ up) for _, n, f in cts)
            row[f"n_{side}"] = len(cts)
        tab = w.table_contacts()
        ht = pb.getContactPoints(w.hand_id, w.table_id, physicsClientId=w.client)
        row["N_hand_table"] = sum(float(p[9]) for p in ht)
        pts = [p for s in ("left", "right") for p, _, _ in w.contacts(s)]
        hp0 = w.hand_pose()
        if pts:
            c = np.mean(np.array(pts), axis=0)
            row["contact_in_hand"] = [float(v) for v in hp0.inverse().apply(c[None])[0]]
            row["contact_in_obj"] = [float(v) for v in w.object_pose().inverse().apply(c[None])[0]]
        row["N_table"] = sum(float(p[9]) for p in tab)
        oh = w.object_in_hand()
        row["obj_in_hand"] = [float(x) for x in oh.t]
        hp = w.hand_pose()
        row["distal_z"] = float(hp.R[2, 1])  # world z of the fingers' direction
        row["fingers"] = {s: w.finger_angle(s) for s in ("left", "right")}
        self.rows.append(row)


def _drift_mm(pts: list[list[float]]) -> list[float] | None:
    return [round((a - b) * 1e3, 1) for a, b in zip(pts[-1], pts[0], strict=True)] if pts \
        else None


def stage_summary(rows: list[dict[str, Any]], weight: float) -> dict[str, Any]:
    """One stage's numbers: forces (N), the weight's share on the table, motions (mm)."""
    if not rows:
        return {}
    y = np.array([r["obj_in_hand"][1] for r in rows])
    tab = np.array([r["N_table"] for r in rows])
    ht = np.array([r["N_hand_table"] for r in rows])
    out: dict[str, Any] = {
        "seconds": round(rows[-1]["t"] - rows[0]["t"], 3),
        "centroid_dy_mm": round(float(y[-1] - y[0]) * 1e3, 2),
        "contact_hand_drift_mm": _drift_mm([r["contact_in_hand"] for r in rows
                                            if "contact_in_hand" in r]),
        "contact_obj_drift_mm": _drift_mm([r["contact_in_obj"] for r in rows
                                           if "contact_in_obj" in r]),
        "table_share_median": round(float(np.median(tab)) / weight, 3),
        "table_lost_share": round(float((tab <= 1e-6).mean()), 3),
        "hand_table_N_max": round(float(ht.max()), 2),
        "distal_z_end": round(rows[-1]["distal_z"], 3),
    }
    for side in ("left", "right"):
        n = np.array([r[f"N_{side}"] for r in rows])
        out[f"N_{side}_median"] = round(float(np.median(n)), 3)
        out[f"N_{side}_max"] = round(float(n.max()), 3)
    return out


def split_pivot(rows: list[dict[str, Any]], step: int) -> dict[str, list[dict[str, Any]]]:
    """The pivot step's rows cut into: tilt (pads high, before the first low) and arc (low)."""
    mine = [r for r in rows if r["step"] == step]
    stages: dict[str, list[dict[str, Any]]] = {"tilt": [], "arc": [], "end": []}
    seen_low = False
    for r in mine:
        low = r["pads"]["left"] == "low"
        if low:
            seen_low = True
            stages["arc"].append(r)
        elif seen_low:
            stages["end"].append(r)
        else:
            stages["tilt"].append(r)
    return stages


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("target")
    ap.add_argument("--budget", type=int, default=4)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--family", default="pivot")
    ap.add_argument("--params", action="append", default=[])
    ap.add_argument("--all", action="store_true", help="also the model-infeasible samples")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    from tools.feasibility_atlas import load_objects, parse_params
    from vftwin.atlas.classify import classify
    from vftwin.atlas.sampling import Lattice
    from vftwin.model.hand import load_hand
    from vftwin.twin.trial import run_trial

    try:
        params = parse_params(a.params) or None
        obj = load_objects([a.target], [])[0]
    except VftwinError as e:
        print(f"pivot_probe: {e}", file=sys.stderr)
        return e.exit_code
    hand = load_hand("reference")
    lat = Lattice(obj, hand, 0.005)
    smps = lat.samples(random.Random(f"{a.seed}:{obj.name}"), a.budget, [a.family])
    out = []
    for smp in smps:
        if not (smp.feasible or a.all):
            continue
        plan = lat.plan_for(smp)
        if plan is None:
            continue
        probe = Probe()
        try:
            res = run_trial(plan, seed=a.seed, params=params, recorder=probe,
                            progress=probe.chain(None))
        except VftwinError as e:
            res = {"error": str(e)}
        oc = classify(res, plan.to_json())
        weight = obj.mass * 9.81
        st = split_pivot(probe.rows, 1)
        s0 = plan.start.state.to_json()
        rec = {"state": {k: s0.get(k) for k in ("d_left", "d_right", "z", "left_face")},
               "feasible": smp.feasible, "outcome": oc["kind"] or oc["twin"],
               "why": oc["why"], "weight_N": round(weight, 3),
               "events": res.get("events", []),
               "stages": {k: stage_summary(v, weight) for k, v in st.items()}}
        out.append(rec)
        if not a.json:
            print(json.dumps(rec))
    if a.json:
        print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
