"""One units policy for every option and input a user types: SI units, plausible ranges.

Lengths are metres, areas square metres, masses kilograms, densities kg/m^3, fractions 0..1.
A value outside its plausible range is an InputError that names the option, the range and,
when the value reads as a common slip (millimetres for metres, grams for kilograms), the value
in the intended unit ("did you mean 52 g? pass --mass 0.052").
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from vftwin.errors import InputError

LENGTH_MIN = 1e-4  # m: a smaller object dimension is taken for a typo
LENGTH_MAX = 1.0  # m: larger ones are probably millimetres (the hand opens to ~0.1 m)
COORD_MAX = 1.0  # m: |coordinate| of a point on an object (object or face frame)
MASS_MIN = 1e-4  # kg (0.1 g)
MASS_MAX = 5.0  # kg: the Panda's payload is 3 kg; larger values are probably grams
DENSITY_MIN = 10.0  # kg/m^3: lighter is probably g/cm^3
DENSITY_MAX = 25_000.0  # kg/m^3: denser than any metal


def _g(x: float) -> str:
    return f"{x:.6g}"


def check_length(value: float, what: str) -> float:
    """A length in metres within [LENGTH_MIN, LENGTH_MAX]; the mm slip is named."""
    v = float(value)
    if not math.isfinite(v) or v < LENGTH_MIN:
        raise InputError(f"{what} must be at least {LENGTH_MIN} m, got {value!r}")
    if v > LENGTH_MAX:
        raise InputError(
            f"{what} = {_g(v)} m is larger than {LENGTH_MAX:g} m: lengths are in metres; "
            f"did you mean {_g(v)} mm? pass {_g(v / 1000)}"
        )
    return v


def check_coordinates(values: Iterable[float], what: str, limit: float = COORD_MAX) -> None:
    """Point coordinates in metres: any |x| above `limit` reads as millimetres."""
    worst = max((abs(float(x)) for x in values), default=0.0)
    if worst > limit:
        raise InputError(
            f"{what}: a coordinate of {_g(worst)} m, larger than {limit:g} m: coordinates are "
            f"in metres; did you mean {_g(worst)} mm? divide by 1000 ({_g(worst / 1000)} m)"
        )


def check_offset(value: float, what: str, limit: float = LENGTH_MAX) -> float:
    """A signed distance in metres (a grasp's d or z): |value| above `limit` reads as mm."""
    v = float(value)
    if not math.isfinite(v):
        raise InputError(f"{what} must be a finite distance in m, got {value!r}")
    if abs(v) > limit:
        raise InputError(
            f"{what} {_g(v)} m is larger than {limit:g} m: distances are in metres; "
            f"did you mean {_g(v)} mm? pass {what} {_g(v / 1000)}"
        )
    return v


def check_tolerance(value: float | None, what: str, limit: float = 0.01) -> float | None:
    """A distance tolerance in metres, >= 0 and at most `limit` (a larger one reads as mm)."""
    if value is None:
        return None
    v = float(value)
    if not math.isfinite(v) or v < 0:
        raise InputError(f"{what} must be a distance >= 0 in m, got {value!r}")
    if v > limit:
        raise InputError(
            f"{what} {_g(v)} m is larger than {limit:g} m: tolerances are in metres; "
            f"did you mean {_g(v)} mm? pass {what} {_g(v / 1000)}"
        )
    return v


def check_mass(value: float | None, what: str = "--mass") -> float | None:
    """A mass in kg within [MASS_MIN, MASS_MAX]; the grams slip is named. None passes."""
    if value is None:
        return None
    v = float(value)
    if not math.isfinite(v) or v <= 0:
        raise InputError(f"{what} must be a positive mass in kg, got {value!r}")
    if v > MASS_MAX:
        raise InputError(
            f"{what} {_g(v)} kg is heavier than {MASS_MAX:g} kg (the arm's payload is 3 kg): "
            f"masses are in kg; did you mean {_g(v)} g? pass {what} {_g(v / 1000)}"
        )
    if v < MASS_MIN:
        raise InputError(f"{what} {_g(v)} kg is lighter than {MASS_MIN:g} kg: masses are in kg")
    return v


def check_density(value: float | None, what: str = "--density") -> float | None:
    """A density in kg/m^3 within [DENSITY_MIN, DENSITY_MAX]; the g/cm^3 slip is named."""
    if value is None:
        return None
    v = float(value)
    if not math.isfinite(v) or v <= 0:
        raise InputError(f"{what} must be a positive density in kg/m^3, got {value!r}")
    if v < DENSITY_MIN:
        raise InputError(
            f"{what} {_g(v)} kg/m^3 is lighter than {DENSITY_MIN:g} kg/m^3: densities are in "
            f"kg/m^3; did you mean {_g(v)} g/cm^3? pass {what} {_g(v * 1000)}"
        )
    if v > DENSITY_MAX:
        raise InputError(f"{what} {_g(v)} kg/m^3 is denser than {DENSITY_MAX:g} kg/m^3")
    return v


def check_friction(value: float | None, what: str = "--friction") -> float | None:
    """A friction coefficient: finite and >= 0 (above 10 is no material pair)."""
    if value is None:
        return None
    v = float(value)
    if not math.isfinite(v) or v < 0 or v > 10:
        raise InputError(f"{what} must be a friction coefficient from 0 to 10, got {value!r}")
    return v


def check_min_area(area: float, floor: float, what: str) -> None:
    """An area (m^2) at least `floor`, with both in mm^2 in the message."""
    if area < floor:
        raise InputError(
            f"{what} is {area * 1e6:.1f} mm², smaller than the planner's minimum contact area "
            f"{floor * 1e6:.0f} mm² ({floor:g} m², min_contact_area): no pad contact fits in it"
        )


def check_fraction(value: float | None, what: str, allow_zero: bool = False) -> float | None:
    """A fraction in (0, 1] ([0, 1] with allow_zero; 0.1 is 10 %); 10 for 10 % is named."""
    if value is None:
        return None
    v = float(value)
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero) or v > 1:
        hint = f"; did you mean {_g(v)} %? pass {_g(v / 100)}" if 1 < v <= 100 else ""
        span = "[0, 1]" if allow_zero else "(0, 1]"
        raise InputError(f"{what} must be a fraction in {span}, got {value!r}{hint}")
    return v
