"""`vftwin view`: one self-contained HTML page of an object, a task's plan, a plan, a trial or a
campaign."""

from __future__ import annotations

import re
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from vftwin.cli.app import CatalogOpt, JsonOpt, app, emit_json, output_file, stderr, stdout
from vftwin.errors import InputError

if TYPE_CHECKING:
    from vftwin.view.markup import Html


def default_output(kind: str, target: str) -> Path:
    """Where the page goes without -o: beside the file viewed, in the campaign folder, or
    `NAME.html` in the current folder for an object or a task."""
    if kind == "campaign":
        from vftwin.campaign.report import VIEW_FILE

        return Path(target) / VIEW_FILE
    if kind in ("plan", "trial"):
        return Path(target).with_suffix(".html")
    return Path(re.sub(r"[^A-Za-z0-9_.-]+", "_", target) + ".html")


def _page(kind: str, thing: Any, target: str, plan_file: Path | None
          ) -> tuple[str, Html, dict[str, Any]]:
    """(title, body, figures) of the page; the body is markup.Html, escaped by construction
    (vftwin/view/markup.py), and every file read went through its schema."""
    from vftwin.view import build

    if kind == "task":
        obj, task, p = thing
        return build.plan_page(p) if p.get("steps") else build.object_page(obj, task)
    if kind == "object":
        return build.object_page(thing)
    if kind == "plan":
        return build.plan_page(thing)
    if kind == "trial":
        return build.trial_page(thing, build.trial_plan(Path(target), plan_file, thing))
    return build.campaign_page(Path(target))


@app.command()
def view(
    target: Annotated[str, typer.Argument(
        help="OBJECT, TASK_ID (planned now), PLAN.json, TRIAL.json or a CAMPAIGN_DIR.")],
    out: Annotated[Path | None, typer.Option(
        "-o", "--out", help="HTML file to write (default: beside the file, DIR/view.html for a "
        "campaign, NAME.html here for an object or task).")] = None,
    plan_file: Annotated[Path | None, typer.Option(
        "--plan", help="The plan a TRIAL.json ran (default: plan.json beside it).")] = None,
    open_it: Annotated[bool, typer.Option("--open", help="Open the page in the browser.")]
    = False,
    time_limit: Annotated[float, typer.Option(
        "--time-limit", help="Planner time limit for a TASK_ID, s.")] = 60.0,
    catalog_dirs: CatalogOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Write an interactive, offline HTML view: the object with faces numbered and regions, a
    plan step by step (pads, friction states, control modes, contact regions), a trial's measured
    contacts beside the predicted ones, or a campaign's verdicts linked to its plans."""
    import time

    from vftwin.view import build

    if out is not None and out.suffix.lower() not in (".html", ".htm"):
        raise InputError(f"-o {out}: the view is an HTML page: name it *.html, not "
                         f"{out.suffix or 'a file without a suffix'!r} (a picture of an object: "
                         "`vftwin objects render NAME -o FILE.png`)")
    output_file(out, "-o", "view.html")
    t0 = time.perf_counter()
    kind, thing = build.resolve(target, catalog_dirs)
    if kind == "task":
        obj, task = thing
        if not json_out:
            stderr.print(f"planning {obj.name}/{task} ...", markup=False)
        from vftwin.planner.api import plan as make_plan

        # the view draws documents (what it reads from files, too)
        p = make_plan(f"{obj.name}/{task}", catalog_dirs=catalog_dirs,
                      time_limit=time_limit).to_json()
        t0 = time.perf_counter()  # the view's time, not the planner's
        if not p.get("steps") and not json_out:
            stderr.print(f"no plan ({p.get('status')}): showing the task's regions",
                         markup=False)
        thing = (obj, task, p)
    try:
        title, body, figs = _page(kind, thing, target, plan_file)
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as e:
        raise InputError(f"cannot draw this {kind}: a key is missing or malformed "
                         f"({type(e).__name__}: {e})", target) from None
    dest = out or default_output(kind, target)
    w = build.write_view(dest, kind, title, body, figs)
    seconds = time.perf_counter() - t0  # reading the input, building the figures, writing
    if open_it:
        import webbrowser

        webbrowser.open(dest.resolve().as_uri())
    if json_out:
        emit_json({"output": str(dest), "kind": kind, "size_mb": round(w.bytes / 1e6, 3),
                   "figure_data_mb": round(w.data_bytes / 1e6, 3),
                   "write_time_s": round(seconds, 3)})
        return
    stdout.print(f"wrote {dest} ({kind} view, {w.bytes / 1e6:.1f} MB, {seconds:.2f} s)",
                 markup=False)
