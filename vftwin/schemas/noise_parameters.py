"""The twin's physical parameters a noise profile may draw, declared once.

Each `NoiseParameter` below is the one home of a parameter: the profile schema's field
(`vftwin.schemas.noise.NoiseParams`), the twin's trial parameter and its reading
(`vftwin.twin.params.TwinParams`, `PERTURBATIONS`), the campaign's draw (its vector length and
physical floor: `vftwin.campaign.noise`), the calibration's search space
(`vftwin.robot.params.CAL_PARAMS`) and the tables in docs/formats.md and docs/robot.md
(rewritten by `python -m vftwin.schemas`) are all made from it. A new parameter: a line here,
then its use where the twin applies it (docs/architecture.md, "Add a noise parameter").
"""

from dataclasses import dataclass
from typing import Literal

Nominal = float | tuple[float, ...]


@dataclass(frozen=True)
class NoiseParameter:
    name: str
    unit: str  # of the value a profile draws: "m", "rad", or "-" (a coefficient or a factor)
    nominal: Nominal  # the twin's value when no profile draws it
    doc: str  # what it is
    # what a calibration fits (vftwin/robot/params.py): a spread of the draw, a factor on the
    # base profile's draw, or the value itself (the failure mechanisms, constant in a trial)
    fit: Literal["spread", "factor", "value"]
    fit_range: tuple[float, float]  # the calibration's search range of that number
    fit_doc: str  # what the fitted number means
    floor: float | None = None  # a draw never goes below (friction >= 0, a body never vanishes)
    positive: bool = False  # the twin refuses a value <= 0
    nonnegative: bool = False  # the twin refuses a value < 0 (0: off)
    most: float | None = None  # the twin refuses a value above (a fraction <= 1)
    axes: int = 1  # a vector of this many numbers (one per axis of the hand frame)

    @property
    def described(self) -> str:
        """What it is, with its unit (the schema's description)."""
        return self.doc if self.unit == "-" else f"{self.unit}: {self.doc}"

    @property
    def fit_unit(self) -> str:
        return "x base" if self.fit == "factor" else self.unit


NOISE_PARAMETERS: tuple[NoiseParameter, ...] = (
    NoiseParameter(
        "pad_mu_high",
        "-",
        1.0,
        "friction coefficient of the pads' high surface "
        "(contact mu = pad x object; nominal: the hand file's friction.high)",
        "factor",
        (0.5, 1.5),
        "high-friction pad surface: factor on the base profile's draw",
        floor=0.0,
    ),
    NoiseParameter(
        "pad_mu_low",
        "-",
        0.05,
        "friction coefficient of the pads' low surface (nominal: the hand file's friction.low)",
        "factor",
        (0.3, 3.0),
        "low-friction pad surface: factor on the base profile's draw",
        floor=0.0,
    ),
    NoiseParameter(
        "object_mu",
        "-",
        1.0,
        "the object's friction coefficient (nominal: the object file's friction)",
        "factor",
        (0.5, 1.5),
        "object friction: factor on its draw",
        floor=0.0,
    ),
    NoiseParameter(
        "mass_scale",
        "-",
        1.0,
        "factor on the object's mass and inertia",
        "factor",
        (0.7, 1.5),
        "object mass: factor on its draw",
        floor=0.01,
        positive=True,
    ),
    NoiseParameter(
        "size_scale",
        "-",
        1.0,
        "factor on the object's size",
        "factor",
        (0.97, 1.03),
        "object size: factor on its draw",
        floor=0.01,
        positive=True,
    ),
    NoiseParameter(
        "grasp_offset",
        "m",
        (0.0, 0.0, 0.0),
        "the object's offset in the hand frame at the start grasp, 3 axes",
        "spread",
        (0.0, 0.004),
        "std of the start grasp's offset per axis (clipped at 3 std)",
        axes=3,
    ),
    NoiseParameter(
        "finger_noise",
        "rad",
        0.0,
        "std on every finger position target",
        "spread",
        (0.0, 0.03),
        "servo position error: std of every finger position target",
    ),
    NoiseParameter(
        "arm_noise",
        "m",
        0.0,
        "std on every arm waypoint",
        "spread",
        (0.0, 0.003),
        "std of every arm waypoint",
    ),
    # the robot's failure mechanisms (vftwin/twin/mechanisms.py, docs/robot.md): physics the
    # twin applies, each off at 0, so a profile that does not name it runs the twin as before
    NoiseParameter(
        "pad_switch_delay",
        "s",
        0.0,
        "a pad's friction change takes effect this long after its command (the variable-"
        "friction mechanism's actuation time); until then the pad keeps its old coefficient",
        "value",
        (0.0, 0.6),
        "a pad's friction change takes effect this long after its command",
        floor=0.0,
        nonnegative=True,
    ),
    NoiseParameter(
        "pad_switch_residual",
        "-",
        0.0,
        "after a switch to low the pad still grips u x this share of the way from low to high "
        "(u uniform in [0, 1], drawn per switch: the high surface partly engaged)",
        "value",
        (0.0, 0.5),
        "a low pad keeps up to this share of the way to high friction (per switch)",
        floor=0.0,
        nonnegative=True,
        most=1.0,
    ),
    NoiseParameter(
        "finger_backlash",
        "rad",
        0.0,
        "lost motion of each finger's gear train: a position finger stops half of it short of "
        "its target in the direction it last moved",
        "value",
        (0.0, 0.06),
        "gear play of each finger",
        floor=0.0,
        nonnegative=True,
    ),
    NoiseParameter(
        "grip_droop",
        "1/s",
        0.0,
        "the grip force falls as exp(-grip_droop x t) over the trial (a servo's current limit "
        "as its motor heats)",
        "value",
        (0.0, 0.25),
        "grip force decays as exp(-droop t) over the trial",
        floor=0.0,
        nonnegative=True,
    ),
    NoiseParameter(
        "pad_spin_friction",
        "m",
        0.0,
        "torsional friction of the pads' contact patches, in either friction state: a pad "
        "resists the object's turn about the contact normal (the PIVOT's arc) with up to this "
        "x the object's friction coefficient x the normal force at each contact point (Bullet's "
        "spinningFriction on the pad links)",
        "value",
        (0.0, 0.008),
        "pads' torsional friction lever (a compliant pad's contact patch twists)",
        floor=0.0,
        nonnegative=True,
    ),
    NoiseParameter(
        "grip_nominal",
        "-",
        0.0,
        "how far the controller sets its move grip from the files' values (the hand's low "
        "friction, the object's friction and mass) rather than the trial's drawn ones: the "
        "estimate is nominal^w x drawn^(1-w); 0 a controller that knows the draws (the twin "
        "as before), 1 a robot's, which knows only its files",
        "value",
        (0.0, 1.0),
        "share of the move grip set from the files' friction and mass, not the draws",
        floor=0.0,
        nonnegative=True,
        most=1.0,
    ),
)
NOISE_BY_NAME: dict[str, NoiseParameter] = {p.name: p for p in NOISE_PARAMETERS}


def _num(v: float) -> str:
    return f"{v:g}"


def profile_table() -> str:
    """The docs' table of the parameters a profile may draw (docs/formats.md)."""
    rows = ["| parameter | unit | nominal | what it is |", "|---|---|---|---|"]
    for p in NOISE_PARAMETERS:
        nom = p.nominal if isinstance(p.nominal, tuple) else (p.nominal,)
        rows.append(f"| `{p.name}` | {p.unit} | {', '.join(map(_num, nom))} | {p.doc} |")
    return "\n".join(rows)


def calibration_table() -> str:
    """The docs' table of what a calibration fits of each parameter (docs/robot.md)."""
    rows = ["| parameter | kind | range | meaning |", "|---|---|---|---|"]
    for p in sorted(NOISE_PARAMETERS, key=lambda p: p.fit != "spread"):
        lo, hi = p.fit_range
        rows.append(f"| `{p.name}` | {p.fit} | {_num(lo)}-{_num(hi)} {p.fit_unit} | {p.fit_doc} |")
    return "\n".join(rows)


def fit_names() -> str:
    """The parameters a calibration may fit, by kind, as a help text says them."""

    def names(fit: str) -> str:
        return ", ".join(p.name for p in NOISE_PARAMETERS if p.fit == fit)

    return (
        f"{names('spread')} (spreads), {names('factor')} (factors on the base profile), "
        f"{names('value')} (failure mechanisms, the value itself)"
    )


DOC_TABLES = {
    "formats.md": ("noise-parameters", profile_table),
    "robot.md": ("calibration-parameters", calibration_table),
}
