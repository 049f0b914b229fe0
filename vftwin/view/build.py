"""The four views (object, plan, trial, campaign) as HTML pages, and what a target names.

`vftwin view OBJECT | TASK_ID | PLAN.json | TRIAL.json | CAMPAIGN_DIR`: `resolve` finds which.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vftwin import palette
from vftwin.errors import InputError
from vftwin.model.objects import ObjectModel, object_from_spec
from vftwin.schemas.plan import PLAN_SCHEMA
from vftwin.schemas.trial import RESULT_SCHEMA as TRIAL_SCHEMA
from vftwin.storage import read_json
from vftwin.view import page, scene, steps


@dataclass
class Written:
    path: Path
    kind: str
    bytes: int
    data_bytes: int  # the figures' JSON (the rest is plotly.js and the page)
    seconds: float


def _task_overlays(obj: ObjectModel, name: str) -> tuple[list[str], list[tuple[str, Any]]]:
    from vftwin.authoring.contact import start_contacts
    from vftwin.errors import VftwinError

    t = obj.tasks[name]
    try:
        c = start_contacts(obj, t.start)
        starts = [(t.start.left_face, c["left"]), (t.start.right_face, c["right"])]
    except (VftwinError, KeyError, ValueError):
        starts = []  # the view still shows the goals
    return [str(g) for g in t.goals], starts


def object_figure(obj: ObjectModel, only_task: str | None = None) -> dict[str, Any]:
    """The object, faces numbered; a menu picks the regions of one task (or all regions)."""
    base = scene.object_traces(obj)
    tasks = [only_task] if only_task else list(obj.tasks)
    used = sorted({g for t in obj.tasks.values() for g in t.goals})
    groups: list[tuple[str, list[dict[str, Any]]]] = []
    if not only_task:
        unused = [r for r in obj.regions if r not in used]
        groups.append(("all regions", scene.region_traces(obj, used, [], unused)))
    for n in tasks:
        goals, starts = _task_overlays(obj, n)
        groups.append((f"task {n}", scene.region_traces(obj, goals, starts)))
    data = list(base)
    spans = []
    for _, trs in groups:
        spans.append((len(data), len(data) + len(trs)))
        data += trs
    for a, b in spans[1:]:
        for t in data[a:b]:
            t["visible"] = False
    buttons = []
    for gi, (label, _) in enumerate(groups):
        vis = [True] * len(base)
        for gj, (a, b) in enumerate(spans):
            vis += [gi == gj] * (b - a)
        buttons.append({"label": label, "method": "update",
                        "args": [{"visible": vis}, {"annotations": [_note(obj, label)]}]})
    layout = {
        "title": {"text": f"{obj.name}: faces numbered", "x": 0.5},
        "scene": scene.scene_layout(obj), "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
        "updatemenus": [{"type": "dropdown", "x": 0.0, "y": 1.0, "xanchor": "left",
                         "yanchor": "top", "buttons": buttons, "active": 0}],
        "annotations": [_note(obj, groups[0][0])],
        "legend": {"x": 1.0, "xanchor": "right", "y": 1.0},
    }
    return {"data": data, "layout": layout}


def _note(obj: ObjectModel, label: str) -> dict[str, Any]:
    if label.startswith("task "):
        t = obj.tasks[label[5:]]
        s = t.start
        text = (f"<b>{obj.name}/{t.name}</b>: start on faces "
                f"{s.left_face} (left) and {s.right_face} (right); goals {', '.join(t.goals)}")
    else:
        text = f"<b>{obj.name}</b>: every region; dashed: regions no task uses"
    return {"text": text, "xref": "paper", "yref": "paper", "x": 0.0, "y": 0.93,
            "xanchor": "left", "showarrow": False, "align": "left", "font": {"size": 13}}


def object_page(obj: ObjectModel, task: str | None = None) -> tuple[str, str, dict[str, Any]]:
    ext = np.ptp(obj.vertices, axis=0) * 1e3
    desc = obj.description.strip().rstrip(".")
    body = (f"<h1>{page.esc(obj.name)}</h1><p class=\"note\">"
            + (f"{page.esc(desc)}. " if desc else "") +
            f"{ext[0]:.1f} × {ext[1]:.1f} × {ext[2]:.1f} mm, {obj.mass * 1e3:.1f} g, "
            f"{len(obj.faces)} faces, {len(obj.regions)} regions, {len(obj.tasks)} tasks. "
            "Drag to rotate, scroll to zoom; the menu at the top left picks a task.</p>"
            + page.legend_html(["start contact", "goal region"])
            + '<div id="fig-object" class="fig"></div>')
    return f"vftwin view: {obj.name}", body, {"fig-object": object_figure(obj, task)}


def _plan_object(plan: dict[str, Any], where: str) -> ObjectModel:
    if plan.get("schema") != PLAN_SCHEMA:
        raise InputError(f"schema is {plan.get('schema')!r}, expected {PLAN_SCHEMA!r}", where)
    for key in ("object_spec", "hand_spec", "start"):
        if not isinstance(plan.get(key), dict):
            raise InputError(f"the plan has no {key!r} mapping", where)
    try:
        return object_from_spec(plan["object_spec"])
    except InputError as e:
        raise InputError(f"object_spec: {e}", where) from None


def plan_section(plan: dict[str, Any], trial: dict[str, Any] | None, fig_id: str
                 ) -> tuple[str, dict[str, Any]]:
    """The figure and step table of a plan (with its trial): body HTML and the figure."""
    obj = _plan_object(plan, str(plan.get("task")))
    tot = plan.get("totals") or {}
    head = (f"{plan.get('task')}: {plan.get('status')}, {len(plan.get('steps', []))} steps, "
            f"cost {tot.get('cost', '–')}; goals {', '.join(map(str, plan.get('goals', [])))}")
    legend = ["goal region", "predicted contact", "pad high friction", "pad low friction"]
    if trial is not None:
        legend.insert(2, "measured contact")
    header, rows = steps.step_table(plan, trial)
    html = (f'<p class="note">{page.esc(head)}</p>' + page.legend_html(legend)
            + f'<div id="{fig_id}" class="fig"></div>' + page.table_html(header, rows))
    return html, steps.steps_figure(obj, plan, trial)


def plan_page(plan: dict[str, Any]) -> tuple[str, str, dict[str, Any]]:
    html, fig = plan_section(plan, None, "fig-plan")
    body = (f"<h1>Plan of {page.esc(plan.get('task'))}</h1>"
            '<p class="note">Outlined: the pads, in the colour of their friction state during '
            "the step; green: the contact regions the planner predicts after it. The slider "
            "and play button go through the steps.</p>" + html)
    return f"vftwin view: plan {plan.get('task')}", body, {"fig-plan": fig}


def trial_page(trial: dict[str, Any], plan: dict[str, Any]) -> tuple[str, str, dict[str, Any]]:
    html, fig = plan_section(plan, trial, "fig-trial")
    fin = trial.get("final") or {}
    ov, pov = fin.get("overlap") or {}, fin.get("predicted_overlap") or {}
    if trial.get("dropped"):
        k = steps.drop_frame(trial)
        verdict = (f'<p class="bad">DROPPED at step {k} of {trial.get("n_steps")}: '
                   f"{page.esc(trial.get('drop_reason'))}</p>")
    else:
        verdict = (f"<p>{trial.get('executed_steps')}/{trial.get('n_steps')} steps, "
                   "the object kept.</p>")
    summary = (f"<p>final goal overlap measured L {steps._pct(ov.get('left'))} / R "
               f"{steps._pct(ov.get('right'))}; predicted L {steps._pct(pov.get('left'))} / R "
               f"{steps._pct(pov.get('right'))}. Arm <code>{page.esc(trial.get('arm'))}</code>, "
               f"seed {page.esc(trial.get('seed'))}, {float(trial.get('sim_time_s', 0)):.1f} s "
               "simulated.</p>")
    events = trial.get("events") or []
    ev = ("<details><summary>events</summary><ul>" + "".join(
        f"<li>{page.esc(e)}</li>" for e in events) + "</ul></details>") if events else ""
    body = (f"<h1>Twin trial of {page.esc(trial.get('task'))}</h1>" + verdict + summary
            + '<p class="note">Green: the contact region the planner predicts after each step; '
            "purple outline: the one the twin measured. Errors per step are in the caption and the "
            "table.</p>" + html + ev)
    return f"vftwin view: trial {trial.get('task')}", body, {"fig-trial": fig}


def _verdict(v: str) -> str:
    c = palette.VERDICTS.get(v, palette.EDGE)
    return f'<span class="verdict" style="background:{c}">{page.esc(v)}</span>'


def campaign_page(root: Path) -> tuple[str, str, dict[str, Any]]:
    """Per task: verdict, failure rate with its interval, overlap points; links to its plan."""
    from vftwin.campaign.store import CampaignStore
    from vftwin.view import campaign

    summary = read_json(root / "summary.json", "campaign summary")
    store = CampaignStore(root)
    records = store.records()
    figs: dict[str, Any] = {"fig-overlap": campaign.overlap_figure(summary, records),
                            "fig-failure": campaign.failure_figure(summary)}
    rows = []
    sections = []
    for i, r in enumerate(summary.get("tasks", [])):
        anchor = f"plan-{i}"
        plan = store.load_plan(r["task"])
        link = (f'<a href="#{anchor}">{page.esc(r["task"])}</a>' if plan and plan.get("steps")
                else page.esc(r["task"]))
        ci = r.get("failure_ci95")
        ov = r.get("overlap") or {}
        rows.append([
            link, _verdict(str(r.get("verdict"))),
            page.esc(f"{r['failures']}/{r['completed']}" if r.get("completed") else "–"),
            page.esc("–" if r.get("failure_rate") is None else f"{100 * r['failure_rate']:.0f} %"),
            page.esc(f"{100 * ci[0]:.0f}–{100 * ci[1]:.0f} %" if ci else "–"),
            page.esc(campaign.overlap_text(ov.get("left"))),
            page.esc(campaign.overlap_text(ov.get("right"))),
            page.esc(r.get("plan_status")),
        ])
        if plan and plan.get("steps"):
            html, fig = plan_section(plan, None, f"fig-{anchor}")
            figs[f"fig-{anchor}"] = fig
            sections.append(f'<details id="{anchor}"><summary>plan of {page.esc(r["task"])}'
                            f"</summary>{html}</details>")
    st = summary.get("settings", {})
    head = ["task", "verdict", "failures", "failure rate", "95 % CI (Wilson)", "overlap L",
            "overlap R", "plan"]
    body = (
        f"<h1>Campaign {page.esc(root.name)}</h1>"
        f"<p class=\"note\">{len(summary.get('tasks', []))} tasks × {st.get('trials')} trials, "
        f"noise profile <code>{page.esc((st.get('noise') or {}).get('name'))}</code>, seed "
        f"{page.esc(st.get('seed'))}. Overlap: mean ± std over the trials that kept the "
        "object. A task's name opens its plan below.</p>"
        + page.table_html(head, rows, raw=True)
        + '<div id="fig-failure" class="fig" style="height:420px"></div>'
        + '<div id="fig-overlap" class="fig" style="height:460px"></div>'
        + "<h2>Plans</h2>" + "".join(sections)
    )
    return f"vftwin view: campaign {root.name}", body, figs


def resolve(target: str, catalog_dirs: list[Path] | None = None) -> tuple[str, Any]:
    """(kind, loaded thing) for a view target: a campaign folder, a plan or trial file, a task
    id or an object name (in that order)."""
    p = Path(target)
    if p.is_dir():
        if not (p / "summary.json").is_file():
            raise InputError("a folder to view must be a campaign folder with summary.json "
                             "(vftwin validate --out DIR)", target)
        return "campaign", p
    if p.is_file() or target.endswith(".json"):
        doc = read_json(p, "plan or trial file")
        schema = doc.get("schema") if isinstance(doc, dict) else None
        if schema == PLAN_SCHEMA:
            return "plan", doc
        if schema == TRIAL_SCHEMA:
            return "trial", doc
        raise InputError(f"schema is {schema!r}: expected a plan ({PLAN_SCHEMA}) or a trial "
                         f"({TRIAL_SCHEMA})", target)
    from vftwin.model.catalog import Catalog

    cat = Catalog(catalog_dirs)
    if "/" in target:
        name, task = target.split("/", 1)
        obj = cat.load(name)
        obj.task(task)  # a clear error for an unknown task
        return "task", (obj, task)
    return "object", cat.load(target)


def trial_plan(trial_path: Path, plan_path: Path | None, trial: dict[str, Any]
               ) -> dict[str, Any]:
    """The plan a trial ran: `--plan`, else plan.json beside the trial (what demo writes)."""
    cand = plan_path or trial_path.with_name("plan.json")
    if not cand.is_file():
        raise InputError("a trial view needs the plan it ran: give --plan PLAN.json "
                         f"(no {cand.name} beside the trial)", str(trial_path))
    plan = read_json(cand, "plan")
    _plan_object(plan, str(cand))
    if plan.get("task") != trial.get("task") or trial.get("n_steps") not in (
            None, len(plan.get("steps", []))):
        raise InputError(f"this plan is of {plan.get('task')} with {len(plan.get('steps', []))} "
                         f"steps, the trial ran {trial.get('task')} with {trial.get('n_steps')}",
                         str(cand))
    return plan


def write_view(out: Path, kind: str, title: str, body: str, figs: dict[str, Any]) -> Written:
    t0 = time.perf_counter()
    page.write(out, title, body, figs)
    data = len(json.dumps(figs, separators=(",", ":")).encode())
    return Written(out, kind, out.stat().st_size, data, time.perf_counter() - t0)
