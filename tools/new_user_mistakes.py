"""Fifty mistakes a new user makes with the CLI, re-run the way a new user would (issue 34).

Following README.md and docs/first-object.md, a newcomer authors `my_box` (30 x 30 x 80 mm,
60 g, goal regions `up1`, `up3`, task `roll_up`, `plan.json`), then makes the mistakes below:
wrong units, regions and start grasps that cannot work, typos in names, malformed files,
destructive edits, campaign folders that do not match, wrong output suffixes, stale inputs,
plugin mistakes. Every case runs the real CLI in-process (`vftwin.cli.main.main`, stdout and
stderr captured) in a scratch `VFTWIN_DATA_DIR` / `VFTWIN_CACHE_DIR` copied from that base,
and hashes the data folder, the work folder and the shipped catalog before and after.

Outcomes:

* **clean**: a non-zero exit (the case's expected code), exactly one stderr line
  `error: ...` that names what is wrong (the case's expected words), nothing on stdout, no
  traceback, nothing changed on disk; or, where the right answer is to go on, exit 0 and a
  `warning:` line with the expected words, and what must be kept is kept;
* **unclear**: the right exit, but the message misses what is wrong or how to fix it (the
  expected words encode that judgement per case);
* **bad**: a wrong exit code, a traceback or internal error, files changed or lost.

    python tools/new_user_mistakes.py [--json FILE] [--markdown FILE] [--only NAME ...]

prints the table and the totals; exit 1 if any case is bad.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import hashlib
import io
import json
import os
import shutil
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

try:
    import vftwin
except ImportError:  # run from a checkout without PYTHONPATH
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    import vftwin

from vftwin.env_vars import environment  # noqa: E402

ROOT = Path(vftwin.__file__).resolve().parents[1]  # the checkout whose CLI is tried

BOX = ["--box", "0.03", "0.03", "0.08"]
START = ["--left-face", "4", "--distal", "0,1,0", "--d-left", "0.1", "--d-right", "0.1"]
UP1 = ["--face", "1", "--rect", "-0.015", "0.01", "0.015", "0.04"]


@dataclass
class Scratch:
    """One case's folders: the data folder (VFTWIN_DATA_DIR) and the work folder (cwd)."""

    data: Path
    work: Path

    def fmt(self, arg: str) -> str:
        return arg.replace("{w}", str(self.work)).replace("{d}", str(self.data))


@dataclass
class Case:
    name: str
    what: str  # the mistake, in the user's words
    args: list[str]
    hint: tuple[str, ...] = ()  # words a clean answer contains (case-insensitive)
    codes: tuple[int, ...] = (2,)
    proceed: bool = False  # the right answer is to go on: exit 0
    warn: bool = False  # proceed: with a `warning:` line holding the hint
    usage: bool = False  # a click usage error (exit 2, click's "Error:" line and usage)
    setup: Callable[[Scratch], None] | None = None
    check: Callable[[Scratch], str | None] | None = None  # proceed: what must be kept
    env: dict[str, str | None] = field(default_factory=dict)
    prefix: str = "error: "  # what the one stderr line starts with
    may_change: tuple[str, ...] = ()  # work-folder paths the command may create (kept work)
    patch: Callable[[], Callable[[], None]] | None = None  # in place while it runs; undo


@dataclass
class Outcome:
    name: str
    what: str
    command: str
    exit: int
    stdout: str
    stderr: str
    outcome: str
    why: str
    changed: list[str]
    seconds: float

    def first_err(self) -> str:
        lines = [x for x in self.stderr.splitlines() if x.strip()]
        return lines[0] if lines else ""


# ---------------------------------------------------------------- running the CLI in-process

def run_cli(args: list[str], env: dict[str, str | None] | None = None,
            cwd: Path | None = None) -> tuple[int, str, str]:
    from vftwin.cli.main import main

    out, err = io.StringIO(), io.StringIO()
    saved = {k: os.environ.get(k) for k in (env or {})}
    old_cwd = os.getcwd()
    try:
        for k, v in (env or {}).items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc = main(args)
            except SystemExit as e:  # pragma: no cover - main catches it
                rc = int(e.code or 0)
            except BaseException as e:  # noqa: BLE001 - a crash is an outcome, not an abort
                import traceback

                traceback.print_exc(file=err)
                rc = 1 if not isinstance(e, KeyboardInterrupt) else 130
    finally:
        os.chdir(old_cwd)
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    return rc, out.getvalue(), err.getvalue()


def must(args: list[str], cwd: Path | None = None) -> str:
    rc, out, err = run_cli(args, cwd=cwd)
    if rc != 0:
        raise RuntimeError(f"setup `vftwin {' '.join(args)}` failed ({rc}): {err.strip()}")
    return out


def snapshot(*roots: Path) -> dict[str, str]:
    """sha256 of every file under the roots (a missing root: no files)."""
    hashes: dict[str, str] = {}
    for root in roots:
        if not root.exists():
            continue
        for p in sorted(root.rglob("*")):
            if p.is_file():
                hashes[str(p)] = hashlib.sha256(p.read_bytes()).hexdigest()
    return hashes


def diff(before: dict[str, str], after: dict[str, str]) -> list[str]:
    out = [f"removed {p}" for p in before if p not in after]
    out += [f"added {p}" for p in after if p not in before]
    out += [f"changed {p}" for p in before if p in after and before[p] != after[p]]
    return out


def installed_dists() -> dict[str, str]:
    from importlib.metadata import distributions

    return {f"dist {d.metadata['Name']}": d.version for d in distributions()}


# ---------------------------------------------------------------- the base the user builds

def build_base(base: Scratch) -> None:
    """The README's worked example, as a newcomer types it, plus its plan."""
    base.data.mkdir(parents=True)
    base.work.mkdir(parents=True)
    os.environ["VFTWIN_DATA_DIR"] = str(base.data)
    must(["objects", "new", "my_box", *BOX, "--mass", "0.06"])
    must(["regions", "add", "my_box", "up1", *UP1])
    must(["regions", "add", "my_box", "up3", "--face", "3", "--rect", "-0.015", "0.01",
          "0.015", "0.04"])
    must(["tasks", "add", "my_box", "roll_up", *START, "--z", "0", "--goal", "up1",
          "--goal", "up3"])
    must(["plan", "my_box/roll_up", "-o", str(base.work / "plan.json")])
    plan = json.loads((base.work / "plan.json").read_text())
    state = measured_state(plan)
    (base.work / "state.json").write_text(json.dumps(state))


def measured_state(plan: dict[str, Any]) -> dict[str, Any]:
    """What a perfect sensor reports at the plan's start (docs/formats.md, "Measured state")."""
    from vftwin.model.hand import Hand
    from vftwin.model.identity import object_digest
    from vftwin.model.objects import object_from_spec
    from vftwin.schemas.plan import Snapshot
    from vftwin.twin.grasp_frames import object_in_hand

    snap = plan["start"]
    obj = object_from_spec(plan["object_spec"])
    oh = object_in_hand(obj, Snapshot.model_validate(snap), Hand.from_spec(plan["hand_spec"]),
                        align="left")
    st = snap["state"]
    fingers = {side: {"face": snap["contact"][side]["face"], "normal_force": 3.0,
                      "n_points": 4, "theta": snap["finger_angles"][side],
                      "d": float(st[f"d_{side}"]), "z": float(st["z"])}
               for side in ("left", "right")}
    return {"object": plan["object_spec"]["name"],
            "object_digest": object_digest(plan["object_spec"]),
            "fingers": fingers,
            "object_in_hand": {"position": oh.t.tolist(), "R": oh.R.tolist()}}


# ---------------------------------------------------------------- setups and checks

def truncate(src: str, dst: str, frac: float = 0.5) -> Callable[[Scratch], None]:
    def setup(s: Scratch) -> None:
        text = (s.work / src).read_text()
        (s.work / dst).write_text(text[: int(len(text) * frac)])

    return setup


def obj_file(s: Scratch) -> Path:
    return s.data / "objects" / "my_box" / "object.json"


def spec(s: Scratch) -> dict[str, Any]:
    return json.loads(obj_file(s).read_text())


def keeps_work(s: Scratch) -> str | None:
    sp = spec(s)
    if set(sp.get("regions", {})) != {"up1", "up3"} or set(sp.get("tasks", {})) != {"roll_up"}:
        return f"regions {sorted(sp.get('regions', {}))}, tasks {sorted(sp.get('tasks', {}))}"
    return None


def edit_mass(s: Scratch) -> None:
    must(["objects", "edit", "my_box", "--mass", "0.08"])


def other_object_state(s: Scratch) -> None:
    st = json.loads((s.work / "state.json").read_text())
    st["object"] = "square_prism"
    st.pop("object_digest", None)
    (s.work / "other_state.json").write_text(json.dumps(st))


def campaign_on_disk(s: Scratch) -> None:
    """A campaign folder of another task (as `validate --out camp` leaves it)."""
    from vftwin.campaign.store import CampaignStore

    store = CampaignStore(s.work / "camp")
    with store.locked():  # as `vftwin validate` holds it
        store.start({"tasks": ["square_prism/1"], "trials": 2, "seed": 0, "arm": "panda",
                     "noise": {"schema": "vftwin-noise/1", "name": "nominal", "params": {}},
                     "planner": {"weight": 1.0}}, resume=False)


def broken_object(s: Scratch) -> None:
    """A second object whose object.json a text editor cut off mid-file."""
    src = obj_file(s).parent
    dst = s.data / "objects" / "cut_box"
    shutil.copytree(src, dst)
    text = (dst / "object.json").read_text().replace('"my_box"', '"cut_box"')
    (dst / "object.json").write_text(text[: len(text) // 2])


def misspelt_hand(s: Scratch) -> None:
    hand = json.loads((ROOT / "vftwin" / "data" / "hands" / "reference.json").read_text())
    hand["finger_lenght"] = hand.pop("finger_length")
    (s.work / "hand.json").write_text(json.dumps(hand, indent=1))


def noise_bad(s: Scratch) -> None:
    noise = json.loads((ROOT / "vftwin" / "data" / "noise" / "default.json").read_text())
    noise["params"]["pad_mu_low"] = {"dist": "uniform", "low": 1.6, "high": 0.6,
                                     "relative": True}
    (s.work / "noise.json").write_text(json.dumps(noise, indent=1))


def plan_of_object(s: Scratch) -> None:
    shutil.copy(obj_file(s), s.work / "object_copy.json")


def plugin_dist(s: Scratch) -> None:
    must(["plugins", "new", "my_slide", "--kind", "primitive", "--dir", str(s.work)])


def triangle(s: Scratch) -> None:
    must(["objects", "new", "tri", "--prism", "0,0 0.03,0 0.015,0.026", "--height", "0.08",
          "--mass", "0.05"])
    must(["regions", "add", "tri", "g1", "--face", "1", "--rect", "-0.01", "0", "0.01", "0.03"])


def folder(name: str) -> Callable[[Scratch], None]:
    def setup(s: Scratch) -> None:
        (s.work / name).mkdir()

    return setup


def single_goal_task(s: Scratch) -> None:
    must(["tasks", "add", "my_box", "one_goal", *START, "--z", "0", "--goal", "up1"])


def ctrl_c() -> Callable[[], None]:
    """Ctrl-C while the campaign runs: KeyboardInterrupt out of the campaign runner (as the
    signal arrives in-process; a real SIGINT to a `vftwin validate` process mid-campaign gives
    the same exit 130 and `interrupted: ... --resume` line)."""
    import vftwin.campaign

    orig = vftwin.campaign.run_campaign

    def interrupted(*a: Any, **k: Any) -> Any:
        raise KeyboardInterrupt

    vftwin.campaign.run_campaign = interrupted  # type: ignore[assignment]

    def undo() -> None:
        vftwin.campaign.run_campaign = orig  # type: ignore[assignment]

    return undo


# ---------------------------------------------------------------- the fifty mistakes

def cases() -> list[Case]:
    t = "my_box/roll_up"
    return [
        # units a newcomer types (mm, g, %)
        Case("box_in_mm", "the box's size in mm", ["objects", "new", "b2", "--box", "30", "30",
             "80"], ("did you mean 30 mm",)),
        Case("mass_in_g", "the mass in grams", ["objects", "new", "b2", *BOX, "--mass", "60"],
             ("did you mean 60 g", "0.06")),
        Case("rect_in_mm", "a region rectangle in mm",
             ["regions", "add", "my_box", "r", "--face", "1", "--rect", "-15", "10", "15", "40"],
             ("mm",)),
        Case("polygon_in_mm", "a region polygon in mm",
             ["regions", "add", "my_box", "r", "--face", "1", "--polygon",
              "-15,10 15,10 15,40 -15,40"], ("mm",)),
        Case("points3d_in_mm", "--points3d in mm",
             ["regions", "add", "my_box", "r", "--points3d",
              "-10,-15,20 10,-15,20 10,-15,35 -10,-15,35"], ("mm",)),
        Case("d_in_mm", "--d-left in mm",
             ["tasks", "add", "my_box", "t2", "--left-face", "4", "--distal", "0,1,0",
              "--d-left", "100", "--d-right", "0.1", "--goal", "up1"], ("did you mean 100 mm",)),
        Case("resolution_in_mm", "plan --resolution in mm",
             ["plan", t, "--resolution", "5"], ("mm",)),
        Case("tolerance_percent", "simulate --gate --tolerance 10 (meaning 10 %)",
             ["simulate", "{w}/plan.json", "--gate", "--tolerance", "10"],
             ("did you mean 10 %",)),
        # regions that cannot work
        Case("region_too_small", "a 5 x 5 mm goal region",
             ["regions", "add", "my_box", "tiny", "--face", "1", "--rect", "0", "0", "0.005",
              "0.005"], ("100 mm²",)),
        Case("region_off_face", "a rectangle wider than the face",
             ["regions", "add", "my_box", "wide", "--face", "1", "--rect", "-0.03", "0", "0.03",
              "0.03"], ("face 1",)),
        Case("region_nonconvex", "a non-convex polygon",
             ["regions", "add", "my_box", "l", "--face", "1", "--polygon",
              "-0.015,-0.03 0.015,-0.03 0.015,-0.01 0,-0.01 0,0.03 -0.015,0.03"], ("convex",)),
        # start grasps that cannot work
        Case("start_in_table", "a start grasp with the pads inside the table",
             ["tasks", "add", "my_box", "t2", *START, "--z", "-0.035", "--goal", "up1"],
             ("table",), codes=(3,)),
        Case("no_opposite_face", "a triangular prism held by a face with no opposite face",
             ["tasks", "add", "tri", "t", "--left-face", "1", "--distal", "0,0,1", "--d-left",
              "0.1", "--d-right", "0.1", "--goal", "g1"], ("face 1", "opposing", "4-5"),
             codes=(2, 3), setup=triangle),
        Case("distal_off_face", "a distal direction out of the face's plane",
             ["tasks", "add", "my_box", "t2", "--left-face", "4", "--distal", "1,0,0",
              "--d-left", "0.1", "--d-right", "0.1", "--goal", "up1"], ("distal",)),
        Case("goal_typo", "a goal region's name mistyped",
             ["tasks", "add", "my_box", "t2", *START, "--goal", "up11"], ("up11", "up1")),
        # typos in names
        Case("object_typo", "plan of a mistyped object", ["plan", "my_bx/roll_up"],
             ("my_bx", "my_box")),
        Case("task_typo", "plan of a mistyped task", ["plan", "my_box/rollup"],
             ("rollup", "roll_up")),
        Case("task_id_without_task", "plan OBJECT instead of OBJECT/TASK", ["plan", "my_box"],
             ("OBJECT/TASK", "my_box/roll_up")),
        Case("noise_typo", "a mistyped noise profile",
             ["simulate", "{w}/plan.json", "--noise", "defualt"], ("defualt", "default")),
        Case("arm_typo", "a mistyped arm", ["simulate", "{w}/plan.json", "--arm", "pandas"],
             ("pandas", "panda")),
        Case("hand_typo", "a mistyped hand", ["plan", t, "--hand", "refrence"],
             ("refrence", "reference")),
        # malformed files
        Case("plan_truncated", "simulate a plan file cut off mid-write",
             ["simulate", "{w}/cut.json"], ("cut.json",), setup=truncate("plan.json",
                                                                         "cut.json")),
        Case("plan_is_object", "simulate an object.json instead of a plan",
             ["simulate", "{w}/object_copy.json"], ("object_copy.json", "plan"),
             setup=plan_of_object),
        Case("hand_file_typo", "a hand file with a misspelt key",
             ["plan", t, "--hand", "{w}/hand.json"], ("finger_lenght",), setup=misspelt_hand),
        Case("noise_file_bad", "a noise profile with low > high",
             ["simulate", "{w}/plan.json", "--noise", "{w}/noise.json"], ("pad_mu_low",),
             setup=noise_bad),
        Case("object_file_cut", "an object.json cut off by an editor",
             ["plan", "cut_box/roll_up"], ("cut_box", "object.json"), setup=broken_object),
        # edits that would destroy work
        Case("new_exists", "objects new on an existing name",
             ["objects", "new", "my_box", *BOX], ("already exists", "objects edit")),
        Case("force_loses_tasks", "--force with a shape the goals no longer fit",
             ["objects", "new", "my_box", "--box", "0.03", "0.03", "0.05", "--force"],
             ("roll_up", "--discard-tasks")),
        Case("force_keeps", "--force with a slightly wider box",
             ["objects", "new", "my_box", "--box", "0.035", "0.035", "0.08", "--force"],
             ("kept",), proceed=True, check=keeps_work),
        Case("remove_used_region", "regions remove of a goal a task uses",
             ["regions", "remove", "my_box", "up1"], ("roll_up", "tasks remove")),
        Case("remove_object_with_tasks", "objects remove without --yes",
             ["objects", "remove", "my_box"], ("--yes",)),
        Case("region_on_shipped", "regions add on a shipped object",
             ["regions", "add", "square_prism", "mine", "--face", "1", "--rect", "-0.01", "0",
              "0.01", "0.02"], ("shipped", "objects new")),
        Case("remove_shipped", "objects remove of a shipped object",
             ["objects", "remove", "square_prism", "--yes"], ("shipped",)),
        # campaigns
        Case("resume_missing", "validate --resume of a folder that is not there",
             ["validate", t, "--out", "{w}/nope", "--resume"], ("does not exist",)),
        Case("resume_mismatch", "validate --resume of another task's campaign",
             ["validate", t, "--out", "{w}/camp", "--resume", "--trials", "2"],
             ("tasks", "my_box/roll_up"), setup=campaign_on_disk),
        Case("plans_from_missing", "validate --plans-from a folder that is not a campaign",
             ["validate", t, "--plans-from", "{w}/old", "--trials", "1", "--out", "{w}/camp"],
             ("old", "no campaign.json")),
        Case("ctrl_c_campaign", "Ctrl-C while a campaign runs",
             ["validate", t, "--trials", "2", "--workers", "1", "--out", "{w}/camp"],
             ("--resume",), codes=(130,), prefix="interrupted: ", may_change=("camp",),
             patch=ctrl_c),
        # outputs and displays
        Case("validate_out_file", "validate --out naming the plan file",
             ["validate", t, "--out", "{w}/plan.json", "--trials", "1"], ("plan.json", "folder")),
        Case("plan_to_folder", "plan -o naming a folder that exists",
             ["plan", t, "-o", "{w}/plans"], ("plans", "folder"), setup=folder("plans")),
        Case("view_png", "view -o x.png", ["view", "my_box", "-o", "{w}/x.png"], ("*.html",)),
        Case("gif_png", "simulate --gif x.png", ["simulate", "{w}/plan.json", "--gif",
                                                 "{w}/x.png"], ("*.gif",)),
        Case("gui_headless", "simulate --gui on a machine without a display",
             ["simulate", "{w}/plan.json", "--gui"], ("display", "--gif"),
             env={"DISPLAY": None, "WAYLAND_DISPLAY": None}),
        # stale and mismatched inputs
        Case("stale_plan", "simulate a plan after changing the object's mass",
             ["simulate", "{w}/plan.json"], ("changed since", "mass"), proceed=True, warn=True,
             setup=edit_mass),
        Case("other_object_state", "vftwin next with a state measured on another object",
             ["next", "--plan", "{w}/plan.json", "--state", "{w}/other_state.json"],
             ("square_prism", "my_box"), setup=other_object_state),
        Case("validate_no_plan", "validate a task that has no plan",
             ["validate", "my_box/one_goal", "--trials", "1", "--workers", "1", "--out",
              "{w}/camp"], ("no plan for my_box/one_goal", "vftwin plan my_box/one_goal"),
             proceed=True, warn=True, setup=single_goal_task),
        Case("plan_single_goal", "a task with one goal region for two fingers",
             ["plan", "my_box/one_goal"], ("face 1 only", "add a goal region on face 3"),
             codes=(3,), setup=single_goal_task),
        Case("task_single_goal", "tasks add with one goal region for two fingers",
             ["tasks", "add", "my_box", "one_goal", *START, "--goal", "up1"],
             ("face(s) 1 only", "face 3"), proceed=True, warn=True),
        # plugins
        Case("plugin_install_module", "plugins install of the module folder, not the dist",
             ["plugins", "install", "{w}/vftwin-my-slide/vftwin_my_slide"],
             ("pyproject.toml",), setup=plugin_dist),
        Case("plugin_uninstall_unknown", "plugins uninstall of a plugin never installed",
             ["plugins", "uninstall", "my_slide"], ("my_slide", "plugins list")),
        Case("plugin_uninstall_vftwin", "plugins uninstall vftwin",
             ["plugins", "uninstall", "vftwin"], ("vftwin",)),
    ]


# ---------------------------------------------------------------- classification

def classify(case: Case, rc: int, out: str, err: str, changed: list[str],
             kept: str | None) -> tuple[str, str]:
    text = out + err
    if "Traceback" in text or "internal error" in text:
        return "bad", "traceback or internal error"
    lines = [x for x in err.splitlines() if x.strip()]
    low = err.lower()
    missing = [h for h in case.hint if h.lower() not in low]
    if case.proceed:
        if rc != 0:
            return "bad", f"exit {rc}, expected 0"
        if kept:
            return "bad", f"lost: {kept}"
        warn = " ".join(x for x in lines if x.startswith("warning:")).lower()
        if case.warn and not warn:
            return "unclear", "no warning line"
        said = warn if case.warn else (out + err).lower()
        gone = [h for h in case.hint if h.lower() not in said]
        if gone:
            return "unclear", f"does not say {gone}"
        return "clean", "went on and said so" + (", kept what it must" if case.check else "")
    if rc == 0:
        return "bad", "exit 0 on a mistake"
    if rc not in case.codes:
        return "bad", f"exit {rc}, expected {'/'.join(map(str, case.codes))}"
    if changed:
        return "bad", f"changed on disk: {changed[0]}" + (
            f" (+{len(changed) - 1})" if len(changed) > 1 else "")
    if case.usage:
        errs = [x for x in lines if x.startswith("Error:")]
        if not errs:
            return "unclear", "no click Error: line"
        if missing:
            return "unclear", f"message lacks {missing}"
        return "clean", "usage error naming the option"
    if len(lines) != 1 or not lines[0].startswith(case.prefix):
        return "unclear", f"{len(lines)} stderr lines, not one `{case.prefix.strip()}` line"
    if out.strip():
        return "unclear", "output on stdout besides the error"
    if missing:
        return "unclear", f"message lacks {missing}"
    return "clean", "one error line naming what and where"


def run_case(case: Case, base: Scratch, root: Path, shipped: dict[str, str]) -> Outcome:
    s = Scratch(root / case.name / "data", root / case.name / "work")
    shutil.copytree(base.data, s.data)
    shutil.copytree(base.work, s.work)
    os.environ["VFTWIN_DATA_DIR"] = str(s.data)
    if case.setup:
        case.setup(s)
    args = [s.fmt(a) for a in case.args]
    plugin = args[0] == "plugins"
    before = snapshot(s.data, s.work)
    dists = installed_dists() if plugin else {}
    shipped_copy = root / case.name / "shipped"
    shutil.copytree(ROOT / "objects", shipped_copy)  # put back after, whatever it does
    t0 = time.perf_counter()
    undo = case.patch() if case.patch else None
    try:
        rc, out, err = run_cli(args, case.env, cwd=s.work)
    finally:
        if undo:
            undo()
    dt = time.perf_counter() - t0
    after = snapshot(s.data, s.work)
    for kept_path in case.may_change:
        inside = str(s.work / kept_path)
        after = {p: h for p, h in after.items() if not p.startswith(inside)}
    shipped_now = diff(shipped, snapshot(ROOT / "objects"))
    if shipped_now:
        shutil.rmtree(ROOT / "objects")
        shutil.copytree(shipped_copy, ROOT / "objects")
    changed = diff(before, after) + shipped_now
    if plugin:
        changed += diff(dists, installed_dists())
    if case.proceed:
        changed = []
    kept = case.check(s) if case.check else None
    outcome, why = classify(case, rc, out, err, changed, kept)
    shown = " ".join(a.replace(str(s.work) + "/", "").replace(str(s.work), ".") for a in args)
    return Outcome(case.name, case.what, "vftwin " + shown, rc, out, err, outcome, why,
                   changed, round(dt, 3))


def run_all(only: list[str] | None = None, keep: Path | None = None) -> list[Outcome]:
    root = Path(keep) if keep else Path(tempfile.mkdtemp(prefix="vftwin-mistakes-"))
    # the cases set VFTWIN_DATA_DIR each; all four are as they were afterwards
    env = {"VFTWIN_DATA_DIR": os.environ.get("VFTWIN_DATA_DIR"),
           "VFTWIN_CACHE_DIR": str(root / "cache"), "VFTWIN_CATALOG": None, "VFTWIN_DEBUG": None}
    try:
        with environment(env):
            base = Scratch(root / "base" / "data", root / "base" / "work")
            build_base(base)
            shipped = snapshot(ROOT / "objects")
            chosen = [c for c in cases() if not only or c.name in only]
            return [run_case(c, base, root / "cases", shipped) for c in chosen]
    finally:
        if not keep:
            shutil.rmtree(root, ignore_errors=True)


def table(results: list[Outcome]) -> str:
    rows = [("case", "command", "exit", "stderr (first line)", "outcome")]
    for r in results:
        cmd = r.command if len(r.command) <= 60 else r.command[:57] + "..."
        first = r.first_err()
        first = first if len(first) <= 90 else first[:87] + "..."
        rows.append((r.name, cmd, str(r.exit), first, r.outcome
                     + ("" if r.outcome == "clean" else f" ({r.why})")))
    widths = [max(len(row[i]) for row in rows) for i in range(4)]
    out = []
    for row in rows:
        out.append("  ".join(row[i].ljust(widths[i]) for i in range(4)) + "  " + row[4])
    return "\n".join(out)


def markdown(results: list[Outcome]) -> str:
    """The list and its outcomes as a Markdown table (for a closing note)."""
    rows = ["| # | case | the mistake | command | exit | outcome |", "|---|---|---|---|---|---|"]
    for i, r in enumerate(results, 1):
        out = r.outcome if r.outcome == "clean" else f"{r.outcome}: {r.why}"
        rows.append(f"| {i} | {r.name} | {r.what} | `{r.command}` | {r.exit} | {out} |")
    return "\n".join(rows) + "\n"


def totals(results: list[Outcome]) -> dict[str, int]:
    t = {"clean": 0, "unclear": 0, "bad": 0}
    for r in results:
        t[r.outcome] += 1
    t["total"] = len(results)
    return t


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", metavar="FILE", type=Path, help="write every case's outcome")
    ap.add_argument("--markdown", metavar="FILE", type=Path,
                    help="write the list and its outcomes as a Markdown table")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="run only these cases")
    ap.add_argument("--keep", metavar="DIR", type=Path,
                    help="scratch folder to use and keep (default: a temporary one)")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    results = run_all(a.only, a.keep)
    tot = totals(results)
    print(table(results))
    print(f"\n{tot['clean']} clean, {tot['unclear']} unclear, {tot['bad']} bad of {tot['total']}"
          f" ({time.perf_counter() - t0:.1f} s)")
    from vftwin.storage import atomic_write_json, atomic_write_text

    if a.json:
        atomic_write_json(a.json, {"totals": tot,
                                   "cases": [copy.deepcopy(r.__dict__) for r in results]})
    if a.markdown:
        atomic_write_text(a.markdown, markdown(results))
    return 1 if tot["bad"] else 0


if __name__ == "__main__":
    sys.exit(main())
