"""Twin validation campaigns: plan each task once, run randomised twin trials in parallel,
record every trial as it finishes, and summarise like the paper's Table I.

Layers: noise (profiles, sampling), seeds, store (the campaign folder), pool /
ray_pool (worker processes), jobs (what a worker runs), stats, plots, report, runner.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

# name -> its module, imported on first use: `vftwin.campaign.gate` (the CLI's exit codes)
# then loads neither the runner nor the twin.
_HOMES = {
    "Campaign": "runner",
    "CampaignConfig": "runner",
    "NoiseProfile": "noise",
    "Progress": "runner",
    "load_profile": "noise",
    "profile_names": "noise",
    "run_campaign": "runner",
    "sample_params": "noise",
    "trial_seed": "seeds",
}


def __getattr__(name: str) -> Any:
    if name in _HOMES:
        value = getattr(import_module(f"vftwin.campaign.{_HOMES[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "Campaign",
    "CampaignConfig",
    "NoiseProfile",
    "Progress",
    "load_profile",
    "profile_names",
    "run_campaign",
    "sample_params",
    "trial_seed",
]
