"""Import PyBullet without its "pybullet build time: ..." banner.

The banner is printed by the C extension at import time straight to file descriptor 2, so
`sys.stderr` redirection does not catch it: fd 2 points at /dev/null for the first import.
"""

from __future__ import annotations

import os
import sys


def import_pybullet_quietly() -> None:
    """Import pybullet once with fd 2 silenced; later imports are free and print nothing."""
    if "pybullet" in sys.modules:
        return
    sys.stderr.flush()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 2)
        import pybullet  # noqa: F401
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)
