"""Per-trial seeds, derived so that a trial's seed depends only on what identifies it."""

from __future__ import annotations

import hashlib

SEED_BITS = 31  # fits every seed API (numpy, random, a C int in PyBullet plugins)


def trial_seed(campaign_seed: int, task_id: str, trial: int) -> int:
    """Seed of trial `trial` of `task_id` in a campaign seeded `campaign_seed`.

    A hash, not a counter: the seed does not change when tasks are added, removed,
    reordered or run on another pool.
    """
    h = hashlib.sha256(f"vftwin-trial:{campaign_seed}:{task_id}:{trial}".encode()).digest()
    return int.from_bytes(h[:8], "big") & ((1 << SEED_BITS) - 1)
