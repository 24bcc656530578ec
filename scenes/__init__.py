"""The scenes: each one file with its parameter dataclass and its Scene (scenes.base)."""
