"""Analytic models: the seeds' own estimates and closed forms, re-implemented (no finite elements)."""
