"""Commands registered on the groups of vftwin.cli.app (filled in by its issue)."""
