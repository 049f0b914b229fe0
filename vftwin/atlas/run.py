"""Running an atlas: sample, build each sample's one-step plan, execute it in the twin,
classify, summarise. Workers are processes (default 1); progress goes to a callback."""

from __future__ import annotations

import random
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from vftwin.atlas.classify import Tolerances, classify
from vftwin.atlas.sampling import UNCHECKED, Lattice, state_record
from vftwin.atlas.summary import by_family
from vftwin.errors import VftwinError
from vftwin.model.hand import Hand
from vftwin.model.objects import ObjectModel
from vftwin.model.rules import DEFAULT_MODEL
from vftwin.planner.settings import RESOLUTION
from vftwin.schemas.plan import PlanFile

ATLAS_SCHEMA = "vftwin-atlas/1"
Progress = Callable[[str], None]


def _trial(job: tuple[PlanFile, str, int, dict[str, Any] | None]) -> dict[str, Any]:
    from vftwin.twin.trial import run_trial

    plan, arm, seed, params = job
    try:
        return run_trial(plan, arm=arm, seed=seed, params=params)
    except VftwinError as e:  # an executor that gives up (a pivot that lost the object)
        return {"error": str(e)}


def sample_record(lat: Lattice, smp: Any, plan: PlanFile | None,
                  result: dict[str, Any] | None, tol: Tolerances) -> dict[str, Any]:
    rec: dict[str, Any] = {
        "family": smp.family, "primitive": smp.primitive, "state": state_record(lat, smp.state),
        "model_feasible": smp.feasible, "model_reason": smp.reason,
        "command": "model" if smp.feasible else "unchecked",
        "outcome": None,
    }
    if plan is None:
        rec["not_executable"] = lat.why_not.get(smp, "no plan")
        return rec
    rec["predicted_after"] = plan.steps[0].after.state.to_json()
    if result is not None:
        rec["outcome"] = classify(result, plan.to_json(), tol)  # documents, as on disk
        if "error" in result:
            return rec
        rec["trial"] = {"dropped": result["dropped"], "drop_reason": result["drop_reason"],
                        "start_grasp": result["start_grasp"], "events": result["events"],
                        "wall_time_s": result["wall_time_s"]}
        if result["steps"]:
            rec["measured_after"] = measured_state(result["steps"][0]["measured"])
    return rec


def measured_state(measured: dict[str, Any]) -> dict[str, Any]:
    """The grasp state as the twin measured it after the step (faces, d, z; m)."""
    f = measured["fingers"]
    return {"left_face": f["left"]["face"], "right_face": f["right"]["face"],
            "d_left": f["left"].get("d"), "d_right": f["right"].get("d"),
            "z": f["left"].get("z")}


def atlas_object(obj: ObjectModel, hand: Hand, *, budget: int, seed: int = 0,
                 arm: str = "panda", params: dict[str, Any] | None = None,
                 resolution: float = RESOLUTION, families: Sequence[str] | None = None,
                 workers: int = 1, tol: Tolerances | None = None,
                 progress: Progress | None = None, model: str = DEFAULT_MODEL
                 ) -> dict[str, Any]:
    """One object's atlas record: samples, their outcomes and the per-family summary."""
    tol = tol or Tolerances()
    t0 = time.perf_counter()
    lat = Lattice(obj, hand, resolution, model)
    smps = lat.samples(random.Random(f"{seed}:{obj.name}"), budget,
                       list(families) if families else None)
    plans = [lat.plan_for(s) for s in smps]
    jobs = [(p, arm, seed, params) for p in plans if p is not None]
    results: list[dict[str, Any]] = []
    if workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(workers) as pool:
            for i, r in enumerate(pool.map(_trial, jobs)):
                results.append(r)
                if progress:
                    progress(f"{obj.name}: {i + 1}/{len(jobs)} trials")
    else:
        for i, job in enumerate(jobs):
            if progress:
                prim = job[0].steps[0].primitive
                progress(f"{obj.name}: trial {i + 1}/{len(jobs)} ({prim})")
            results.append(_trial(job))
    it = iter(results)
    recs = [sample_record(lat, s, p, next(it) if p is not None else None, tol)
            for s, p in zip(smps, plans, strict=True)]
    return {"samples": recs, "families": by_family(recs),
            "params": next((r["params"] for r in results if "params" in r), None),
            "seconds": round(time.perf_counter() - t0, 2)}


def atlas(objects: Sequence[ObjectModel], hand: Hand, *, budget: int, seed: int = 0,
          arm: str = "panda", params: dict[str, Any] | None = None, resolution: float = RESOLUTION,
          families: Sequence[str] | None = None, workers: int = 1,
          tol: Tolerances | None = None, progress: Progress | None = None,
          model: str = DEFAULT_MODEL) -> dict[str, Any]:
    """The atlas document (schema vftwin-atlas/1) of several objects."""
    tol = tol or Tolerances()
    t0 = time.perf_counter()
    out: dict[str, Any] = {
        "schema": ATLAS_SCHEMA, "hand": hand.name, "model": model, "arm": arm, "seed": seed,
        "budget_per_family": budget, "resolution": resolution,
        "params_overrides": dict(params or {}), "tolerances": tol.record(),
        "unchecked_command": UNCHECKED, "objects": {},
    }
    for obj in objects:
        rec = atlas_object(obj, hand, budget=budget, seed=seed, arm=arm, params=params,
                           resolution=resolution, families=families, workers=workers, tol=tol,
                           progress=progress, model=model)
        out["objects"][obj.name] = rec
        if out.get("params") is None:
            out["params"] = rec["params"]
    out["elapsed_s"] = round(time.perf_counter() - t0, 2)
    return out
