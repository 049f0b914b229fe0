"""Twin validation campaigns: plan each task once, run randomised twin trials in parallel,
record every trial as it finishes, and summarise like the paper's Table I.

Layers: noise (profiles, sampling), seeds, store (the campaign folder), pool /
ray_pool (worker processes), jobs (what a worker runs), stats, plots, report, runner.
"""

from vftwin.campaign.noise import NoiseProfile, load_profile, profile_names, sample_params
from vftwin.campaign.runner import Campaign, CampaignConfig, Progress, run_campaign
from vftwin.campaign.seeds import trial_seed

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
