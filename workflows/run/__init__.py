"""The run infrastructure: command lines, result sets, provenance, identities, checkpoints, fields."""
