"""Measured friction/normal ratio of the pad contacts: does a pad that is switched to low
friction really slide with the low coefficient?

`FrictionProbe` is a recorder for `run_trial` (attach / finish): on every tick after a pad was
switched it sums, over the contact points of that pad with the object, the lateral friction
forces (Bullet's two friction directions) and the normal force, and keeps the ratio for ticks
on which the object slides along the pad (relative speed above `min_speed`) on persistent
contacts (`settle` ticks after the switch). Both pad models report through `World.contact_link`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pybullet as pb

from vftwin.twin.grasp_frames import SIDES


@dataclass
class FrictionProbe:
    settle: int = 3  # ticks after a switch before the contacts count as persistent
    min_speed: float = 0.002  # m/s: slip speed along the pad that counts as sliding
    ratios: dict[str, list[float]] = field(default_factory=lambda: {"high": [], "low": []})
    _since: dict[str, int] = field(default_factory=dict)
    _state: dict[str, str] = field(default_factory=dict)

    def attach(self, world: Any) -> None:
        world.on_tick.append(self.tick)

    def finish(self, world: Any, plan: Any, last: Any) -> None:
        return None

    def tick(self, w: Any) -> None:
        for side in SIDES:
            state = w.pad_state.get(side, "high")
            if self._state.get(side) != state:
                self._state[side], self._since[side] = state, 0
            self._since[side] += 1
            if self._since[side] <= self.settle:
                continue
            r = _ratio(w, side, self.min_speed)
            if r is not None:
                self.ratios[state].append(r)

    def summary(self) -> dict[str, Any]:
        return {s: {"ticks": len(v), "median": float(np.median(v)) if v else None,
                    "p90": float(np.percentile(v, 90)) if v else None}
                for s, v in self.ratios.items()}


def _ratio(w: Any, side: str, min_speed: float) -> float | None:
    """Lateral / normal force over the pad's contacts with the object, while it slides."""
    c, link = w.client, w.contact_link(side)
    pts = pb.getContactPoints(w.object_id, w.hand_id, -1, link, physicsClientId=c)
    normal = sum(p[9] for p in pts)
    if not pts or normal <= 1e-6:
        return None
    lin, ang = pb.getBaseVelocity(w.object_id, physicsClientId=c)
    st = pb.getLinkState(w.hand_id, link, computeLinkVelocity=1, physicsClientId=c)
    pad_v, pad_w, pad_x = np.array(st[6]), np.array(st[7]), np.array(st[0])
    obj_x = np.array(pb.getBasePositionAndOrientation(w.object_id, physicsClientId=c)[0])
    slip = []
    for p in pts:
        x, n = np.array(p[5]), np.array(p[7])
        v_obj = np.array(lin) + np.cross(np.array(ang), x - obj_x)
        v_pad = pad_v + np.cross(pad_w, x - pad_x)
        rel = v_obj - v_pad
        slip.append(np.linalg.norm(rel - (rel @ n) * n))
    if max(slip) < min_speed:
        return None
    # each point's friction is at most mu times its normal force: sliding reaches it
    lateral = sum(float(np.hypot(p[10], p[12])) for p in pts)
    return lateral / normal
