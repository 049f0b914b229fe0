"""The files a view reads, each through its schema: a malformed one is one InputError line
naming the file and the field (exit 2), never a traceback or a half-drawn page.

    plan files          vftwin.schemas.plan.PlanFile       (vftwin-plan/1)
    trial files         vftwin.schemas.trial.TrialResult   (vftwin-trial/1)
    DIR/summary.json    SummaryFile below                  (vftwin-campaign-summary/1)
    DIR/trials.jsonl    vftwin.schemas.campaign.CampaignTrial, by vftwin.campaign.store

The summary has no file schema of its own (vftwin/campaign/report.py writes it); `SummaryFile`
types what the campaign view reads from it and lets the rest through.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import Field

from vftwin.errors import InputError
from vftwin.schemas.base import FreeText, OpenRecord, integer, number
from vftwin.schemas.plan import TaskId
from vftwin.schemas.validate import parse
from vftwin.storage import read_json

SUMMARY_SCHEMA = "vftwin-campaign-summary/1"  # = vftwin.campaign.report.SUMMARY_SCHEMA
Share = number("", lo=0.0, hi=1.0 + 1e-9)
Percentish = number("", lo=-1e9, hi=1e9)
Count = integer(lo=0)


class MeanStd(OpenRecord):
    mean: Percentish | None = None  # type: ignore[valid-type]
    std: Percentish | None = None  # type: ignore[valid-type]


class SideOverlap(OpenRecord):
    left: MeanStd | None = None
    right: MeanStd | None = None


class SummaryTask(OpenRecord):
    task: TaskId
    verdict: FreeText | None = None
    failures: Count | None = None  # type: ignore[valid-type]
    completed: Count | None = None  # type: ignore[valid-type]
    failure_rate: Share | None = None  # type: ignore[valid-type]
    failure_ci95: list[Share] | None = Field(None, min_length=2, max_length=2)  # type: ignore[valid-type]
    overlap: SideOverlap | None = None
    plan_status: FreeText | None = None


class SummaryNoise(OpenRecord):
    name: FreeText | None = None


class SummarySettings(OpenRecord):
    trials: integer(lo=1) | None = None  # type: ignore[valid-type]
    seed: integer(lo=0) | None = None  # type: ignore[valid-type]
    noise: SummaryNoise | None = None


class SummaryFile(OpenRecord):
    schema_: Literal["vftwin-campaign-summary/1"] = Field(alias="schema")
    settings: SummarySettings = Field(default_factory=SummarySettings)
    tasks: list[SummaryTask] = Field(default_factory=list)


def read_summary(path: Path) -> dict[str, Any]:
    """DIR/summary.json, validated (InputError naming the file and the field)."""
    doc = read_json(path, "campaign summary")
    parse(SummaryFile, doc, str(path))
    return doc


def check_trial(doc: Any, where: str) -> dict[str, Any]:
    """A trial file's document, validated against TrialResult."""
    from vftwin.schemas.trial import TrialResult

    try:
        parse(TrialResult, doc, None)
    except InputError as e:
        raise InputError(f"cannot draw this trial: not a valid vftwin-trial/1 file: {e}",
                         where) from None
    return doc


def check_plan(doc: Any, where: str) -> dict[str, Any]:
    """A plan file's document, validated against PlanFile (its hand_spec against HandFile)."""
    from vftwin.schemas.plan import PlanFile

    parse(PlanFile, doc, where)
    return doc
