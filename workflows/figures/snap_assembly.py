"""Figure: the thesis' full assembly (Appendix A) for the three specimens — the elliptical dome,
the flat ring and the rigid outer cap, with the points P1…P9 — from geometry.dome_shape.assembly_points.
(Geometry only: no result files are read.)

Writes results/snap_through/assembly.png.
"""

from __future__ import annotations

import math

import numpy as np

from geometry.dome_shape import DomeGeometry, assembly_points
from parameters.published import SPECIMENS
from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS


def ellipse_arc(a, b, y_from, y_to, n=200):
    y = np.linspace(y_from, y_to, n)
    return a * np.sqrt(np.clip(1 - (y / b) ** 2, 0, None)), y


# P5, P6, P7 lie within a few mm of each other on the base plane: their labels go apart
LABEL_OFFSETS = {"P1": (4, -10, "left"), "P3": (4, -10, "left"), "P5": (0, 7, "center"), "P6": (-5, 5, "right"),
                 "P7": (5, 4, "left"), "P8": (6, -5, "left"), "P9": (-4, -10, "right")}


def main() -> None:
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.6))
    for ax, (case, g) in zip(axes, SPECIMENS.items()):
        A, B, t, th = g["A"], g["B"], g["t"], g["theta"]
        geo = DomeGeometry(A, B, t, th)
        asm = assembly_points(A, B, t, th)
        P = asm["points"]
        yb, tr = geo.y_base, asm["t_r"]
        # dome and ring (one solid)
        xo, yo = ellipse_arc(A + t / 2, B + t / 2, yb, B + t / 2)
        xi, yi = ellipse_arc(A - t / 2, B - t / 2, yb - tr, B - t / 2)
        solid_x = np.concatenate([xo[::-1], [P["P7"][0], P["P8"][0]], xi])
        solid_y = np.concatenate([yo[::-1], [P["P7"][1], P["P8"][1]], yi])
        for sgn in (1, -1):
            ax.fill(sgn * solid_x, solid_y, color="#9ecae1", lw=0.6, ec="k")
        # rigid outer cap (a circle of radius R_o about (0, Δ), wall t_o, θ_o = 90°)
        Ro, d, to = asm["R_o"], asm["delta"], asm["t_o"]
        phi = np.linspace(-math.pi / 2, math.pi / 2, 200)
        cx = np.concatenate([(Ro + to / 2) * np.sin(phi), (Ro - to / 2) * np.sin(phi[::-1])])
        cy = np.concatenate([d + (Ro + to / 2) * np.cos(phi), d + (Ro - to / 2) * np.cos(phi[::-1])])
        ax.fill(cx, cy, color="0.75", lw=0.6, ec="k")
        for name, (x, y) in P.items():
            ax.plot(x, y, "o", color="crimson", ms=3)
            dx, dy, ha = LABEL_OFFSETS.get(name, (4, 3, "left"))
            ax.annotate(name, (x, y), textcoords="offset points", xytext=(dx, dy), ha=ha, fontsize=8,
                        color="crimson")
        ax.axhline(yb, color="k", ls=":", lw=0.6)
        ax.set_aspect("equal")
        ax.set_xlim(right=asm["R_r"] + 4.0)   # room for the labels of P7, P8
        ax.set_title(f"{case.replace('B', 'B = ')} mm: R_o = {Ro:.2f}, Δ = {d:.2f}, R_r = {asm['R_r']:.2f} mm",
                     fontsize=9)
        ax.set_xlabel("x (mm)")
    axes[0].set_ylabel("y (mm)")
    save(fig, RESULTS / "snap_through" / "assembly.png", [])


if __name__ == "__main__":
    figure_cli(main, __doc__)
