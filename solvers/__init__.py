"""Scene-agnostic algorithms: SNES set-up, continuation (arc-length / volume control), time steppers."""
