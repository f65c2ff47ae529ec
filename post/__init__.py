"""Post-processing: the paper's plots (matplotlib), mode shapes (pyvista, off-screen) and the
self-contained case report. The only package that imports matplotlib and pyvista; it reads
results (``contact.SweepResult``, ``contact.SimulationResult``, ``rom.StructureModes``) and
never recomputes them."""

from post.plots import (
    MOTION_COLORS,
    figure_png,
    plot_contact_forces,
    plot_gaps,
    plot_interaction_diagram,
    plot_modal_coordinates,
    plot_nodal_diameter_diagram,
    plot_sweep,
)
from post.report import Parameter, ReportImage, build_report, representative_speeds
from post.shapes import nodal_diameter_angles, render_pair, render_travelling_wave

__all__ = [
    "MOTION_COLORS", "Parameter", "ReportImage",
    "build_report", "figure_png", "nodal_diameter_angles", "plot_contact_forces", "plot_gaps",
    "plot_interaction_diagram", "plot_modal_coordinates", "plot_nodal_diameter_diagram",
    "plot_sweep", "render_pair", "render_travelling_wave", "representative_speeds",
]
