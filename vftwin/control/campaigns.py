"""`vftwin validate --compare-loops`: one campaign open loop, one closed loop, same seeds.

The two campaigns share the trial seeds (they derive from the campaign seed, the task and
the trial number) and so the sampled physical parameters; the closed-loop campaign reuses the
open-loop campaign's plans, so both start from the same plan.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any

from vftwin.campaign.runner import CampaignConfig, run_campaign
from vftwin.campaign.store import CampaignStore
from vftwin.control.closed_loop import closed_loop_job
from vftwin.control.report import compare_loops, markdown, write_comparison


def compare_campaigns(cfg: CampaignConfig, on_progress: Callable[[Any], None] | None = None
                      ) -> dict[str, Any]:
    """Run DIR/open then DIR/closed (each a full campaign, resumable), then compare."""
    root = Path(cfg.out)
    open_cfg = dataclasses.replace(cfg, out=root / "open", loop="open")
    closed_cfg = dataclasses.replace(cfg, out=root / "closed", loop="closed",
                                     plans_from=root / "open")
    open_sum = run_campaign(open_cfg, on_progress=on_progress)
    closed_sum = run_campaign(closed_cfg, on_progress=on_progress,
                              closed_loop_job=closed_loop_job)
    o_store, c_store = CampaignStore(open_cfg.out), CampaignStore(closed_cfg.out)
    tasks = set(open_sum["settings"]["tasks"])
    o_recs = [r for r in o_store.records() if r["task"] in tasks]
    c_recs = [r for r in c_store.records() if r["task"] in tasks]
    plans = {t: o_store.load_plan(t) for t in tasks}
    doc = compare_loops(o_recs, c_recs, open_dir=open_cfg.out, closed_dir=closed_cfg.out,
                        noise=str(open_sum["settings"]["noise"].get("name", "?")),
                        plans={t: p for t, p in plans.items() if p is not None})
    root.mkdir(parents=True, exist_ok=True)
    files = write_comparison(root, doc)
    return {**doc, "files": {**files, "open_report": open_sum["files"]["report"],
                             "closed_report": closed_sum["files"]["report"]},
            "markdown": markdown(doc)}
