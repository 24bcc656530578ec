"""One script per figure; each reads only results/ (re-plotting never re-solves)."""
