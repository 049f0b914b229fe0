"""Robot trial records (schema vftwin-robot-trials/1): what a lab brings back from its robot.

A JSON Lines file, one record a line, each record either

* a **trial** (`"kind": "trial"`): one execution of a plan on the robot: its task, the plan
  (its file, or the SHA-256 of the file's bytes, or both), the outcome (`completed`, `dropped`
  with the step it dropped at, or `aborted`: stopped by the operator or the controller, the
  object still held; neither a success nor a drop), the final goal overlap per finger when it
  was measured, optionally the measured state after each step (issue 10's `MeasuredState`, as a
  robot's driver reports it) and free notes; or
* the **totals** of an object (`"kind": "totals"`): how many trials ran and how many dropped,
  with the mean overlap of the held trials when published, and the tasks those trials may have
  been (the paper's Table I gives only these: which of an object's tasks ran is not published,
  so a model of the totals mixes over the listed tasks' plans).

Step numbers are the robot's: `drop_step` k >= 1 is the k-th step of the plan, 0 a drop
while grasping, before the first step.
"""


from typing import Annotated, Literal

from pydantic import Field, RootModel, model_validator

from vftwin.schemas.base import Fraction, FreeText, Name, Record, integer
from vftwin.schemas.measured import MeasuredState
from vftwin.schemas.plan import TaskId

ROBOT_TRIALS_SCHEMA = "vftwin-robot-trials/1"
OUTCOMES = ("completed", "dropped", "aborted")
SHA256_PATTERN = r"^[0-9a-f]{64}$"
MAX_STEPS = 10_000  # measured states per trial (a plan has tens of steps)

Sha256 = Annotated[str, Field(pattern=SHA256_PATTERN,
                              description="SHA-256 of the plan file's bytes, 64 hex digits")]
Count = integer(lo=0, hi=10**9)


class FingerOverlap(Record):
    left: Fraction | None = None
    right: Fraction | None = None


class PlanRef(Record):
    """Which plan ran: its file (relative to the records file, or absolute), its hash, or both."""

    file: Annotated[str, Field(min_length=1, max_length=4096)] | None = None
    sha256: Sha256 | None = None

    @model_validator(mode="after")
    def _one(self) -> "PlanRef":
        if self.file is None and self.sha256 is None:
            raise ValueError("a plan needs its file or its sha256")
        return self


class RobotTrial(Record):
    schema_: Literal["vftwin-robot-trials/1"] = Field(alias="schema")
    kind: Literal["trial"]
    task: TaskId
    object: Name | None = Field(None, description="the task's object (default: from the task)")
    plan: PlanRef | None = None
    trial: Count | None = Field(None, description="the lab's trial number")  # type: ignore[valid-type]
    outcome: Literal["completed", "dropped", "aborted"]
    drop_step: Count | None = Field(  # type: ignore[valid-type]
        None, description="dropped: the step it dropped at (1 = the first step, 0 = while "
        "grasping); null: not recorded")
    overlap: FingerOverlap | None = Field(None, description="final goal overlap per finger "
                                          "(contact area in the goal over contact area)")
    steps: list[MeasuredState] | None = Field(None, max_length=MAX_STEPS,
                                              description="measured state after each step")
    notes: FreeText = ""

    @model_validator(mode="after")
    def _outcome(self) -> "RobotTrial":
        if self.drop_step is not None and self.outcome != "dropped":
            raise ValueError(f"drop_step is for a dropped trial, not a {self.outcome} one")
        if self.object is not None and self.object != self.task.split("/", 1)[0]:
            raise ValueError(f"object {self.object!r} is not the object of task {self.task!r}")
        return self

    @property
    def object_name(self) -> str:
        return self.object or self.task.split("/", 1)[0]


class RobotTotals(Record):
    schema_: Literal["vftwin-robot-trials/1"] = Field(alias="schema")
    kind: Literal["totals"]
    object: Name
    tasks: list[TaskId] | None = Field(None, description="the tasks the trials may have been "
                                       "(default: every task of the object)")
    trials: integer(lo=1, hi=10**9)  # type: ignore[valid-type]
    dropped: Count  # type: ignore[valid-type]
    aborted: Count = 0  # type: ignore[valid-type]
    plan_trials: integer(lo=1, hi=10**9) | None = Field(  # type: ignore[valid-type]
        None, description="trials the robot ran of each plan it chose: it ran trials / "
        "plan_trials of the tasks' plans, this many times each (which ones is not known; the "
        "paper: 5); none: any plan per trial")
    overlap_mean: Fraction | None = Field(None, description="mean final goal overlap of the "
                                          "held trials, both fingers")
    overlap_of: Literal["object", "all"] = Field(
        "object", description="object: overlap_mean is this object's; all: it is one figure "
        "for every record of the file that says all (a published pooled mean)")
    source: FreeText = ""
    notes: FreeText = ""

    @model_validator(mode="after")
    def _counts(self) -> "RobotTotals":
        if self.dropped + self.aborted > self.trials:
            raise ValueError(f"dropped + aborted ({self.dropped + self.aborted}) is more than "
                             f"trials ({self.trials})")
        if self.plan_trials is not None and self.trials % self.plan_trials:
            raise ValueError(f"trials ({self.trials}) is not a whole number of plans of "
                             f"plan_trials ({self.plan_trials}) trials each")
        for t in self.tasks or []:
            if t.split("/", 1)[0] != self.object:
                raise ValueError(f"task {t!r} is not a task of object {self.object!r}")
        return self


class RobotRecord(RootModel[Annotated[RobotTrial | RobotTotals, Field(discriminator="kind")]]):
    """One line of a vftwin-robot-trials/1 file: a trial or an object's totals."""


__all__ = ["OUTCOMES", "ROBOT_TRIALS_SCHEMA", "PlanRef", "RobotRecord", "RobotTotals",
           "RobotTrial"]
