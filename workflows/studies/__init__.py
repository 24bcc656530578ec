"""Studies: many runs of the scenes, each answering one question (one module per study)."""
