"""Twin validation campaigns: plan each task once, run randomised twin trials in parallel,
record every trial as it finishes, and summarise like the paper's Table I.

Layers: noise (profiles, sampling), seeds, store (the campaign folder), pool /
ray_pool (worker processes), jobs (what a worker runs), stats, plots, report, runner.
"""

from __future__ import annotations

from vftwin.lazy_exports import lazy_exports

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


__getattr__ = lazy_exports(__name__, _HOMES)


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
