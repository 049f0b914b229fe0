"""`python -m vftwin ...`: the same as the `vftwin` command."""

import sys

from vftwin.cli.main import main

sys.exit(main())
