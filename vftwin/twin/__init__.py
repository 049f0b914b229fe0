"""The PyBullet twin. Importing any of it imports PyBullet first, without its banner."""

from vftwin.twin.quiet_import import import_pybullet_quietly

import_pybullet_quietly()
