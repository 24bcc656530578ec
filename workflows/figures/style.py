"""Shared figure plumbing: a quiet matplotlib style and atomic saving with provenance."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from workflows.output import atomic_write, read_json  # noqa: E402
from workflows.provenance import git_revision  # noqa: E402

plt.rcParams.update({
    "figure.dpi": 110, "savefig.dpi": 150, "font.size": 9, "axes.grid": True, "grid.alpha": 0.3,
    "axes.spines.top": False, "axes.spines.right": False, "legend.frameon": False,
    "figure.constrained_layout.use": True,
})


def load_meta(directory: Path) -> dict:
    return read_json(Path(directory) / "meta.json")


def save(fig, path: Path, sources: list[Path]) -> None:
    """Save `fig` as PNG atomically; the PNG's metadata names its data files and git revision."""
    path = Path(path)
    meta = {"Software": "softshell " + git_revision(), "Source": ", ".join(str(s) for s in sources)}
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format="png", bbox_inches="tight", metadata=meta)
    plt.close(fig)
    print(f"wrote {path}")
