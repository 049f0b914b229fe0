"""Physical parameters of one trial: nominal values and the campaign's perturbations."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields, make_dataclass
from typing import Any

from vftwin.errors import InputError
from vftwin.model.hand import Hand
from vftwin.schemas.noise_parameters import NOISE_BY_NAME, NOISE_PARAMETERS, NoiseParameter

PAD_MODELS = ("dual-surface", "friction")
PERTURBATIONS = tuple(p.name for p in NOISE_PARAMETERS)


def _number(name: str, v: Any) -> float:
    """A numeric twin parameter's value, or an InputError that names it."""
    if isinstance(v, bool) or not isinstance(v, (int, float, str)):
        raise InputError(f"twin parameter {name} must be a number (got {v!r})")
    try:
        return float(v)
    except ValueError:
        raise InputError(f"twin parameter {name} must be a number (got {v!r})") from None


def _perturbation(p: NoiseParameter, v: Any) -> float | tuple[float, ...]:
    """A perturbation's value as the twin takes it, or an InputError that names it."""
    if p.axes > 1:
        if not isinstance(v, (list, tuple)) or len(v) != p.axes:
            raise InputError(f"{p.name} must be {p.axes} numbers ({p.unit})")
        return tuple(_number(p.name, x) for x in v)
    return _number(p.name, v)


@dataclass(frozen=True)
class _Seeded:
    seed: int = 0


# the trial's seed, then one field per noise parameter (pad_mu_high, ..., arm_noise) at its
# nominal value: the one declaration, vftwin/schemas/noise_parameters.py
_Perturbed = make_dataclass(
    "_Perturbed", [(p.name, tuple[float, ...] if p.axes > 1 else float,
                    field(default=p.nominal)) for p in NOISE_PARAMETERS],
    bases=(_Seeded,), frozen=True, namespace={"__module__": __name__})


@dataclass(frozen=True)
class TwinParams(_Perturbed):  # type: ignore[misc, valid-type]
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
    # deg: the roll ends once the new face lies this close to flat on the position pad (in the
    # hand plane, held SEAT_S; vftwin/plugins_builtin/twin_executors.py). At 1.5 the face can
    # stay ~1.5 deg off the pad and the slide after the roll seats it, moving that pad's
    # contact ~0.9 mm beyond its step; 0.5 measured in docs/slide_twin.md (not the default)
    roll_flat_tol_deg: float = 1.5
    # deg: once flat, the roll goes on seating the face until it lies this close to flat
    # (held SEAT_S), keeping the position finger the hand's roll_end_margin off its stop; >=
    # roll_flat_tol_deg: no seating (the roll as it was before 2026-12-25, docs/slide_twin.md)
    roll_seat_tol_deg: float = 0.5
    # rad: the start hand's distal direction in the world, about the vertical from +x (away
    # from the robot); the object is placed in front of the hand's fingertips either way
    hand_heading: float = -math.pi / 2

    @classmethod
    def from_dict(cls, seed: int, hand_spec: dict[str, Any] | Hand, params: dict[str, Any] | None,
                  object_mu: float = 1.0) -> TwinParams:
        """Nominal values from the hand (pad friction, pad model and stiffness, the move grip:
        the `Hand` its file makes, the one home of those values; an empty spec: the twin's
        defaults) and the object (its friction), then the perturbations in `params`."""
        hand = hand_spec if isinstance(hand_spec, Hand) else (
            Hand.from_spec(hand_spec) if hand_spec else None)
        if hand is None:
            base = cls(seed=seed, object_mu=float(object_mu))
        else:
            base = cls(seed=seed, pad_mu_high=hand.mu_high, pad_mu_low=hand.mu_low,
                       object_mu=float(object_mu),
                       pad_model=hand.pad_model if hand.pad_model is not None else cls.pad_model,
                       pad_stiffness=(hand.pad_stiffness if hand.pad_stiffness is not None
                                      else cls.pad_stiffness),
                       move_grip_fraction=hand.move_grip_fraction)
        if not params:
            return base
        known = {f.name for f in fields(cls)}
        bad = sorted(set(params) - known)
        if bad:
            raise InputError(f"unknown twin parameter(s): {', '.join(bad)} "
                             f"(perturbations: {', '.join(PERTURBATIONS)})")
        vals = asdict(base)
        for k, v in params.items():
            if k in NOISE_BY_NAME:
                vals[k] = _perturbation(NOISE_BY_NAME[k], v)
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
        positive = [p.name for p in NOISE_PARAMETERS if p.positive]
        if any(vals[k] <= 0 for k in positive):
            raise InputError(f"{' and '.join(positive)} must be > 0")
        for p in NOISE_PARAMETERS:
            if p.nonnegative and not vals[p.name] >= 0:
                raise InputError(f"{p.name} must be >= 0 (0: off)")
            if p.most is not None and vals[p.name] > p.most:
                raise InputError(f"{p.name} must be at most {p.most:g}")
        if not vals["roll_flat_tol_deg"] > 0:
            raise InputError("roll_flat_tol_deg must be an angle > 0 deg")
        if not vals["roll_seat_tol_deg"] > 0:
            raise InputError("roll_seat_tol_deg must be an angle > 0 deg")
        if not vals["object_slab"] >= 0:
            raise InputError("object_slab must be a thickness >= 0 m (0: one convex hull)")
        return cls(**vals)

    def record(self) -> dict[str, Any]:
        d = asdict(self)
        for p in NOISE_PARAMETERS:
            if p.axes > 1:
                d[p.name] = list(d[p.name])
        return d
