"""vftwin: region-based within-hand manipulation planning and its PyBullet twin.

Plugin authors mark their hook implementations with `@vftwin.hookimpl` (vftwin/hookspecs.py).
"""

from vftwin.hookspecs import hookimpl

__all__ = ["hookimpl"]
