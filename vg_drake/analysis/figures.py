"""Matplotlib figures of the analysis: stability maps of the coupled loop over the hand's stiffness and
damping (:func:`stability_maps_figure`, with the standard set :func:`standard_stability_maps`), and the
passivity of linear models over frequency (:func:`passivity_figure`)."""

from dataclasses import dataclass, replace

import matplotlib.pyplot as plt
import numpy as np

from vg_drake.analysis.coupled import CoupledAxis, hand_grid, stability_map
from vg_drake.analysis.linearize import LinearModel


@dataclass(frozen=True)
class StabilityPanel:
    title: str
    stiffness: np.ndarray
    damping: np.ndarray
    margins: np.ndarray  # rows: damping, columns: stiffness

    @property
    def stable_fraction(self) -> float:
        return float(np.mean(self.margins < 0))


PAPER_AXIS = CoupledAxis(mass=20.0 / 400.0, damping=20.0, stiffness=0.0)


def standard_stability_maps(points: int = 25) -> list[StabilityPanel]:
    """Rows: a massless hand impedance (the simulated operator's), then a hand of 0.3 kg and of 1.5 kg held
    rigidly; columns: the paper's gains continuous and at 1 kHz, with the on-wire stiffness K = 2000 N/m,
    with D = 80 N s/m, and with D = 80 N s/m behind a 50 1/s force filter."""
    stiffness, damping = hand_grid(points)
    designs = [
        ("continuous, D=20, D/M=400", replace(PAPER_AXIS, time_step=0.0)),
        ("1 kHz, D=20, D/M=400", PAPER_AXIS),
        ("1 kHz, D=20, D/M=400, K=2000", replace(PAPER_AXIS, stiffness=2000.0)),
        ("1 kHz, D=80, D/M=400", replace(PAPER_AXIS, damping=80.0, mass=80.0 / 400.0)),
        ("1 kHz, D=80, D/M=50", replace(PAPER_AXIS, damping=80.0, mass=80.0 / 50.0)),
    ]
    panels = []
    for hand_mass in (0.0, 0.3, 1.5):
        for title, axis in designs:
            margins = stability_map(axis, stiffness, damping, hand_mass)
            panels.append(StabilityPanel(f"{title}\nhand mass {hand_mass:g} kg", stiffness, damping, margins))
    return panels


def stability_maps_figure(panels: list[StabilityPanel], columns: int = 5):
    """One panel per map: green where the loop is stable, red where not, the boundary drawn."""
    rows = int(np.ceil(len(panels) / columns))
    figure, axes = plt.subplots(rows, columns, figsize=(3.2 * columns, 3.0 * rows), squeeze=False)
    for axis, panel in zip(axes.flat, panels, strict=False):
        K, B = np.meshgrid(panel.stiffness, panel.damping)
        axis.contourf(
            K, B, (panel.margins < 0).astype(float), levels=[-0.5, 0.5, 1.5], colors=["#f4a6a6", "#a6e3a6"]
        )
        if np.any(panel.margins < 0) and np.any(panel.margins >= 0):
            axis.contour(K, B, panel.margins, levels=[0.0], colors="k", linewidths=1.0)
        axis.set_xscale("log")
        axis.set_yscale("log")
        axis.set_title(panel.title, fontsize=8)
        axis.set_xlabel("hand stiffness K_h [N/m]", fontsize=8)
        axis.set_ylabel("hand damping B_h [N s/m]", fontsize=8)
        axis.tick_params(labelsize=7)
    for axis in list(axes.flat)[len(panels) :]:
        axis.set_visible(False)
    figure.suptitle("Coupled hand-robot loop, one axis: stable (green) / unstable (red)")
    figure.tight_layout()
    return figure


def passivity_figure(models: dict[str, LinearModel], omega_rad_per_s: np.ndarray | None = None):
    """The smallest eigenvalue of He G (normalized by its largest magnitude) over frequency per model:
    passive where it is >= 0 (see :mod:`vg_drake.analysis.passivity`)."""
    figure, axis = plt.subplots(figsize=(8, 4))
    for name, model in models.items():
        reduced = model.without_hidden_boundary_modes()
        top = np.pi / reduced.time_step if not reduced.continuous else 2 * np.pi * 5000.0
        omega = omega_rad_per_s if omega_rad_per_s is not None else np.geomspace(2 * np.pi * 0.1, top, 600)
        omega = omega[omega <= top]
        G = reduced.frequency_response(omega)
        H = 0.5 * (G + np.conj(np.transpose(G, (0, 2, 1))))
        values = np.linalg.eigvalsh(H)[:, 0]
        axis.semilogx(omega / (2 * np.pi), values / np.max(np.abs(values)), label=name)
    axis.axhline(0.0, color="k", linewidth=0.8)
    axis.set_xlabel("frequency [Hz]")
    axis.set_ylabel("min eig He G (normalized)")
    axis.set_title("Passivity at the hand port: passive where >= 0")
    axis.legend(fontsize=8)
    figure.tight_layout()
    return figure
