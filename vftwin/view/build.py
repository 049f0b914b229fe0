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
from vftwin.view import inputs, page, scene, steps
from vftwin.view.markup import Html, html, join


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
        "title": {"text": html("{}: faces numbered", obj.name), "x": 0.5},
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
        text = html("<b>{}/{}</b>: start on faces {} (left) and {} (right); goals {}",
                    obj.name, t.name, s.left_face, s.right_face, ", ".join(t.goals))
    else:
        text = html("<b>{}</b>: every region; dashed: regions no task uses", obj.name)
    return {"text": text, "xref": "paper", "yref": "paper", "x": 0.0, "y": 0.93,
            "xanchor": "left", "showarrow": False, "align": "left", "font": {"size": 13}}


def object_page(obj: ObjectModel, task: str | None = None) -> tuple[str, Html, dict[str, Any]]:
    ext = np.ptp(obj.vertices, axis=0) * 1e3
    desc = obj.description.strip().rstrip(".")
    body = html(
        '<h1>{}</h1><p class="note">{}{:.1f} × {:.1f} × {:.1f} mm, {:.1f} g, {} faces, '
        "{} regions, {} tasks. Drag to rotate, scroll to zoom; the menu at the top left picks "
        'a task.</p>{}<div id="fig-object" class="fig"></div>',
        obj.name, f"{desc}. " if desc else "", ext[0], ext[1], ext[2], obj.mass * 1e3,
        len(obj.faces), len(obj.regions), len(obj.tasks),
        page.legend_html(["start contact", "goal region"]))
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
                 ) -> tuple[Html, dict[str, Any]]:
    """The figure and step table of a plan (with its trial): body HTML and the figure."""
    obj = _plan_object(plan, str(plan.get("task")))
    tot = plan.get("totals") or {}
    ps = tot.get("predicted_success")  # the success model's (vftwin/risk): the plan holds
    risk = f", risk lambda {tot['risk']:g}" if tot.get("risk") else ""
    head = (f"{plan.get('task')}: {plan.get('status')}, {len(plan.get('steps', []))} steps, "
            f"cost {tot.get('cost', '–')}{risk}; predicted success "
            f"{'–' if ps is None else f'{100 * float(ps):.1f} %'}; "
            f"goals {', '.join(map(str, plan.get('goals', [])))}")
    legend = ["goal region", "predicted contact", "pad high friction", "pad low friction"]
    if trial is not None:
        legend.insert(2, "measured contact")
    header, rows = steps.step_table(plan, trial)
    section = html('<p class="note">{}</p>{}<div id="{}" class="fig"></div>{}', head,
                   page.legend_html(legend), fig_id, page.table_html(header, rows))
    return section, steps.steps_figure(obj, plan, trial)


def plan_page(plan: dict[str, Any]) -> tuple[str, Html, dict[str, Any]]:
    section, fig = plan_section(plan, None, "fig-plan")
    body = html('<h1>Plan of {}</h1><p class="note">Outlined: the pads, in the colour of their '
                "friction state during the step; green: the contact regions the planner "
                "predicts after it. The slider and play button go through the steps.</p>{}",
                plan.get("task"), section)
    return f"vftwin view: plan {plan.get('task')}", body, {"fig-plan": fig}


def trial_page(trial: dict[str, Any], plan: dict[str, Any]) -> tuple[str, Html, dict[str, Any]]:
    section, fig = plan_section(plan, trial, "fig-trial")
    fin = trial.get("final") or {}
    ov, pov = fin.get("overlap") or {}, fin.get("predicted_overlap") or {}
    if trial.get("dropped"):
        verdict = html('<p class="bad">DROPPED at step {} of {}: {}</p>',
                       steps.drop_frame(trial), trial.get("n_steps"), trial.get("drop_reason"))
    else:
        verdict = html("<p>{}/{} steps, the object kept.</p>", trial.get("executed_steps"),
                       trial.get("n_steps"))
    summary = html("<p>final goal overlap measured L {} / R {}; predicted L {} / R {}. Arm "
                   "<code>{}</code>, seed {}, {:.1f} s simulated.</p>",
                   steps._pct(ov.get("left")), steps._pct(ov.get("right")),
                   steps._pct(pov.get("left")), steps._pct(pov.get("right")), trial.get("arm"),
                   trial.get("seed"), float(trial.get("sim_time_s", 0)))
    events = trial.get("events") or []
    ev = html("<details><summary>events</summary><ul>{}</ul></details>",
              join(html("<li>{}</li>", e) for e in events)) if events else Html()
    body = html('<h1>Twin trial of {}</h1>{}{}<p class="note">Green: the contact region the '
                "planner predicts after each step; purple outline: the one the twin measured. "
                "Errors per step are in the caption and the table.</p>{}{}",
                trial.get("task"), verdict, summary, section, ev)
    return f"vftwin view: trial {trial.get('task')}", body, {"fig-trial": fig}


def _verdict(v: str) -> Html:
    c = palette.VERDICTS.get(v, palette.EDGE)
    return html('<span class="verdict" style="background:{}">{}</span>', c, v)


def campaign_page(root: Path) -> tuple[str, Html, dict[str, Any]]:
    """Per task: verdict, failure rate with its interval, overlap points; links to its plan."""
    from vftwin.campaign.store import CampaignStore
    from vftwin.view import campaign

    summary = inputs.read_summary(root / "summary.json")
    store = CampaignStore(root)
    records = store.records()  # every line through CampaignTrial (InputError naming the line)
    figs: dict[str, Any] = {"fig-overlap": campaign.overlap_figure(summary, records),
                            "fig-failure": campaign.failure_figure(summary)}
    rows: list[list[Any]] = []
    sections = []
    for i, r in enumerate(summary.get("tasks", [])):
        anchor = f"plan-{i}"
        plan = store.load_plan(r["task"])
        if plan and plan.get("steps"):  # drawn below: through the plan schema first
            _plan_object(plan, str(store.plan_path(r["task"])))
            inputs.check_plan(plan, str(store.plan_path(r["task"])))
        link: Any = (html('<a href="#{}">{}</a>', anchor, r["task"]) if plan and plan.get("steps")
                     else r["task"])
        ci = r.get("failure_ci95")
        ov = r.get("overlap") or {}
        rows.append([
            link, _verdict(str(r.get("verdict"))),
            f"{r['failures']}/{r['completed']}" if r.get("completed") else "–",
            "–" if r.get("failure_rate") is None else f"{100 * r['failure_rate']:.0f} %",
            f"{100 * ci[0]:.0f}–{100 * ci[1]:.0f} %" if ci else "–",
            campaign.overlap_text(ov.get("left")),
            campaign.overlap_text(ov.get("right")),
            r.get("plan_status"),
        ])
        if plan and plan.get("steps"):
            section, fig = plan_section(plan, None, f"fig-{anchor}")
            figs[f"fig-{anchor}"] = fig
            sections.append(html('<details id="{}"><summary>plan of {}</summary>{}</details>',
                                 anchor, r["task"], section))
    st = summary.get("settings") or {}
    head = ["task", "verdict", "failures", "failure rate", "95 % CI (Wilson)", "overlap L",
            "overlap R", "plan"]
    body = html(
        '<h1>Campaign {}</h1><p class="note">{} tasks × {} trials, noise profile <code>{}</code>, '
        "seed {}. Overlap: mean ± std over the trials that kept the object. A task's name opens "
        "its plan below.</p>{}"
        '<div id="fig-failure" class="fig" style="height:420px"></div>'
        '<div id="fig-overlap" class="fig" style="height:460px"></div><h2>Plans</h2>{}',
        root.name, len(summary.get("tasks", [])), st.get("trials"),
        (st.get("noise") or {}).get("name"), st.get("seed"), page.table_html(head, rows),
        join(sections))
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
            _plan_object(doc, target)
            return "plan", inputs.check_plan(doc, target)
        if schema == TRIAL_SCHEMA:
            return "trial", doc  # validated by trial_plan, once its plan is found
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
    """The plan a trial ran: `--plan`, else plan.json beside the trial (what demo writes).
    Both are validated against their schemas (InputError naming the file)."""
    cand = plan_path or trial_path.with_name("plan.json")
    if not cand.is_file():
        raise InputError("a trial view needs the plan it ran: give --plan PLAN.json "
                         f"(no {cand.name} beside the trial)", str(trial_path))
    plan = read_json(cand, "plan")
    _plan_object(plan, str(cand))
    inputs.check_plan(plan, str(cand))
    if plan.get("task") != trial.get("task") or trial.get("n_steps") not in (
            None, len(plan.get("steps", []))):
        raise InputError(f"this plan is of {plan.get('task')} with {len(plan.get('steps', []))} "
                         f"steps, the trial ran {trial.get('task')} with {trial.get('n_steps')}",
                         str(cand))
    inputs.check_trial(trial, str(trial_path))
    return plan


def write_view(out: Path, kind: str, title: str, body: Html, figs: dict[str, Any]) -> Written:
    t0 = time.perf_counter()
    page.write(out, title, body, figs)
    data = len(json.dumps(figs, separators=(",", ":")).encode())
    return Written(out, kind, out.stat().st_size, data, time.perf_counter() - t0)
