"""The re-planning controller's memory file (`vftwin next --memory FILE`, vftwin-controller/1).

What the controller carries from one call to the next: the current plan's steps, the index
of its next step, the snapshot the plan predicts now, the counts (steps executed, re-plans,
planning time, cost executed) and every decision. Written by the controller
(vftwin/control/controller.py, `save_memory`) and read back by it, never trusted: the schema
here types every field, `check_memory` what a schema cannot say (the next step within the
plan, the steps numbered in order, the counts consistent with each other, the prediction
the one of the step just executed), and the controller the faces against its object.
"""


from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field, JsonValue

from vftwin.schemas.base import Flag, FreeText, Record, Seconds, integer
from vftwin.schemas.plan import Cost, PlanStep, Snapshot, TaskId

MEMORY_SCHEMA = "vftwin-controller/1"
Count = integer(lo=0, hi=10**9)


class DecisionRecord(Record):
    """One decision as recorded (docs/formats.md, "Controller decision"): the fields the
    controller reads back are typed, the rest (measured, estimate, deviation, attempts, ...)
    is kept as written, JSON values only."""

    model_config = ConfigDict(extra="allow")
    __pydantic_extra__: dict[str, JsonValue] = Field(init=False)  # type: ignore[assignment]

    executed: Count
    action: Literal["step", "stop"]
    reason: FreeText
    replanned: Flag


class ControllerMemory(Record):
    schema_: Literal["vftwin-controller/1"] = Field(alias="schema")
    task: TaskId
    steps: Annotated[list[PlanStep], Field(description="the current plan's steps")]
    next_index: Annotated[Count, Field(description="the current plan's next step (0-based; "
                                                   "the number of steps is: the plan is spent)")]
    expected: Snapshot | None = Field(description="the snapshot the plan predicts now "
                                                  "(null: no plan yet)")
    executed: Annotated[Count, Field(description="primitives executed in all")]
    replans: Count
    planning_time_s: Seconds
    planning_nodes: Count = Field(0, description="search expansions of the re-plans so far "
                                  "(0 in files written before it was recorded)")
    cost_executed: Cost
    done: Flag
    last_replan_cost: Cost | None = Field(description="cost to go of the last re-plan's plan")
    decisions: list[DecisionRecord]


def check_memory(rec: ControllerMemory, doc: dict[str, Any]) -> str | None:
    """What is inconsistent in a memory record (`doc` the document it was read from), as
    'field: what' for an InputError; None when nothing is."""
    n = len(rec.steps)
    if rec.next_index > n:
        return f"next_index: {rec.next_index} is past the end of the plan's {n} steps"
    for i, step in enumerate(rec.steps):
        if step.index != i:
            return f"steps.{i}.index: expected step index {i}, got {step.index}"
    if rec.next_index > 0 and doc.get("expected") != doc["steps"][rec.next_index - 1]["after"]:
        return (f"expected: not the prediction of the step just executed "
                f"(steps.{rec.next_index - 1}.after)")
    if rec.executed < rec.next_index:
        return (f"executed: {rec.executed} primitives executed, but the plan is at step "
                f"{rec.next_index}")
    if len(rec.decisions) < rec.executed:
        return f"decisions: {len(rec.decisions)} decisions for {rec.executed} steps executed"
    if rec.replans > len(rec.decisions):
        return f"replans: {rec.replans} re-plans in {len(rec.decisions)} decisions"
    steps_taken = sum(d.action == "step" for d in rec.decisions)
    if steps_taken != rec.executed:
        return f"executed: {rec.executed}, but {steps_taken} decisions were steps"
    for i, d in enumerate(rec.decisions):
        if d.executed != sum(x.action == "step" for x in rec.decisions[:i]):
            return f"decisions.{i}.executed: {d.executed} is not the steps before it"
    if rec.done and not rec.decisions:
        return "done: true, but no decision was made"
    return None
