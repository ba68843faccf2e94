"""Writing the generated tables and plots: every file atomically (``navzoo.core.atomic``).

A rebuild killed half-way leaves each table and plot either as it was or complete, never
truncated."""

from __future__ import annotations

from pathlib import Path

from navzoo.core.atomic import atomic_save, atomic_write_text

__all__ = ["save_figure", "write_table"]


def save_figure(fig, path: Path, dpi: int = 110) -> Path:
    """``fig.savefig`` as a PNG into ``path`` atomically (the folder is made), then close the figure."""
    import matplotlib.pyplot as plt

    try:
        atomic_save(path, lambda f: fig.savefig(f, format="png", dpi=dpi))
    finally:
        plt.close(fig)
    return Path(path)


def write_table(path: Path, text: str) -> Path:
    """Write a generated Markdown file atomically (the folder is made)."""
    return atomic_write_text(path, text)
