"""Physical parameters of one trial: nominal values and the campaign's perturbations."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

from vftwin.errors import InputError

PAD_MODELS = ("dual-surface", "friction")
# The robot's failure mechanisms (issue 31, docs/robot.md "Failure mechanisms"): each one
# off at 0, so a profile that does not name it runs the twin as before.
MECHANISMS = ("pad_switch_delay", "pad_switch_residual", "finger_backlash", "grip_droop")
PERTURBATIONS = ("pad_mu_high", "pad_mu_low", "object_mu", "mass_scale", "size_scale",
                 "grasp_offset", "finger_noise", "arm_noise", *MECHANISMS)


def _number(name: str, v: Any) -> float:
    """A numeric twin parameter's value, or an InputError that names it."""
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise InputError(f"twin parameter {name} must be a number (got {v!r})")
    try:
        return float(v)
    except ValueError:
        raise InputError(f"twin parameter {name} must be a number (got {v!r})") from None


@dataclass(frozen=True)
class TwinParams:
    seed: int = 0
    pad_mu_high: float = 1.0  # pad lateral friction (contact mu = pad x object)
    pad_mu_low: float = 0.05
    object_mu: float = 1.0
    mass_scale: float = 1.0
    size_scale: float = 1.0
    grasp_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  # m, object in the hand frame
    finger_noise: float = 0.0  # rad std on every finger position target
    arm_noise: float = 0.0  # m std on every arm waypoint
    # -- failure mechanisms of the real hand (MECHANISMS; all off at 0) --
    # s: a pad's friction changes this long after the command (the variable-friction
    # mechanism's actuation time): until then the pad keeps its old coefficient
    pad_switch_delay: float = 0.0
    # fraction: after a switch to low the pad still grips u x this share of the way from low
    # to high (u uniform in [0, 1], drawn per switch: the high surface partly engaged)
    pad_switch_residual: float = 0.0
    # rad: lost motion of each finger's gear train; a position finger stops half of it short
    # of its target in the direction it last moved
    finger_backlash: float = 0.0
    # 1/s: the grip force falls as exp(-grip_droop x t) over the trial (a servo's current
    # limit as its motor heats)
    grip_droop: float = 0.0
    # simulation and controller settings (not perturbations)
    dt: float = 1.0 / 240.0
    solver_iterations: int = 50
    # Bullet's solver stops early once its residual is below this (0: always run all the
    # iterations). Measured at 1e-4: ~1.3x faster, 13 of 24 paper tasks end to end (12 at 0),
    # but the curved prism's clockwise rotation lands 16 deg off (5 deg at 0): off by default.
    solver_residual: float = 0.0
    grip_force: float = 3.0  # N: pad normal force held by the torque-controlled finger
    # of the force at which low pads would lift the object (the hand file's physics block,
    # where the planner's move_tipping constraint reads it too)
    move_grip_fraction: float = 0.2
    friction_anchor: bool = True  # anchor on a pad exactly while it is high (TWIN.md)
    # how a pad changes friction: "dual-surface" (a high pad and a low insert, coincident,
    # switched by collision filters) or "friction" (one surface whose lateralFriction is
    # changed at run time, friction anchors off): vftwin/twin/world.py
    pad_model: str = "friction"
    # "friction" only: renew the pad's contact points with the object at a switch. Without it
    # a mesh object's persistent points keep the old coefficient (measured friction/normal
    # 0.26 on a pad switched to 0.05: tests/twin/test_pad_models.py)
    pad_renew: bool = True
    pad_stiffness: float = 800.0  # N/m: rubber pad contact stiffness (0 = rigid)
    # m: a mesh object's collision hull is cut across its z axis into slabs about this thick,
    # one convex shape (and one contact manifold) each; 0: one hull. On one hull a pad pressed
    # on a face gets 1 contact point at first touch and 2-3 after a second where a box gets 4,
    # and the curved prism dropped in 40 % of the default campaign's trials, a sharp copy
    # simulated as a box in 6 %: vftwin/twin/shapes.py `slabs`, docs/rotation_twin.md
    object_slab: float = 0.01
    finger_kp: float = 0.3
    arm_kp: float = 0.3
    arm_force: float = 500.0  # N: force limit of the hand's mount constraint (panda, floating)
    air_gap: float = 0.02  # m: object's clearance above the table during in-air primitives
    # rad: the start hand's distal direction in the world, about the vertical from +x (away
    # from the robot); the object is placed in front of the hand's fingertips either way
    hand_heading: float = -math.pi / 2

    @classmethod
    def from_dict(cls, seed: int, hand_spec: dict[str, Any], params: dict[str, Any] | None,
                  object_mu: float = 1.0) -> TwinParams:
        """Nominal values from the hand file (pad friction) and the object (its friction),
        then the perturbations in `params`."""
        fr = hand_spec.get("friction", {}) or {}
        pads = {k: v for k, v in (hand_spec.get("pads") or {}).items() if v is not None}
        base = cls(seed=seed, pad_mu_high=float(fr.get("high", 1.0)),
                   pad_mu_low=float(fr.get("low", 0.05)), object_mu=float(object_mu),
                   pad_model=str(pads.get("pad_model", cls.pad_model)),
                   pad_stiffness=float(pads.get("pad_stiffness", cls.pad_stiffness)),
                   move_grip_fraction=float((hand_spec.get("physics") or {}).get(
                       "move_grip_fraction", cls.move_grip_fraction)))
        if not params:
            return base
        known = {f.name for f in fields(cls)}
        bad = sorted(set(params) - known)
        if bad:
            raise InputError(f"unknown twin parameter(s): {', '.join(bad)} "
                             f"(perturbations: {', '.join(PERTURBATIONS)})")
        vals = asdict(base)
        for k, v in params.items():
            if k == "grasp_offset":
                if not isinstance(v, (list, tuple)) or len(v) != 3:
                    raise InputError("grasp_offset must be 3 numbers (m)")
                vals[k] = tuple(_number(k, x) for x in v)
            elif k in ("seed", "solver_iterations"):
                vals[k] = int(_number(k, v))
            elif k in ("friction_anchor", "pad_renew"):
                vals[k] = bool(v)
            elif k == "pad_model":
                if v not in PAD_MODELS:
                    raise InputError(f"pad_model must be one of {', '.join(PAD_MODELS)} "
                                     f"(got {v!r})")
                vals[k] = str(v)
            else:
                vals[k] = _number(k, v)
        if vals["mass_scale"] <= 0 or vals["size_scale"] <= 0:
            raise InputError("mass_scale and size_scale must be > 0")
        bad_m = [k for k in MECHANISMS if not vals[k] >= 0]
        if bad_m:
            raise InputError(f"{bad_m[0]} must be >= 0 (0: off)")
        if vals["pad_switch_residual"] > 1:
            raise InputError("pad_switch_residual must be a fraction in [0, 1]")
        if not vals["object_slab"] >= 0:
            raise InputError("object_slab must be a thickness >= 0 m (0: one convex hull)")
        return cls(**vals)

    def record(self) -> dict[str, Any]:
        d = asdict(self)
        d["grasp_offset"] = list(self.grasp_offset)
        return d
