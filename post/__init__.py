"""Post-processing: the paper's plots (matplotlib), mode shapes (pyvista, off-screen) and the
self-contained case report. The only package that imports matplotlib and pyvista; it reads
results (``contact.SweepResult``, ``contact.SimulationResult``, ``rom.StructureModes``) and
never recomputes them."""

from post.plots import (
    MOTION_COLORS,
    campbell_lines,
    figure_png,
    plot_campbell,
    plot_contact_forces,
    plot_energy_by_diameter,
    plot_friction_forces,
    plot_gap_heatmap,
    plot_gaps,
    plot_interaction_diagram,
    plot_modal_coordinates,
    plot_nodal_diameter_diagram,
    plot_spectrogram,
    plot_stress,
    plot_study_map,
    plot_sweep,
    plot_zzenf,
    zzenf_points,
)
from post.report import Parameter, ReportImage, build_report, history_speeds
from post.shapes import nodal_diameter_angles, render_pair, render_travelling_wave

__all__ = [
    "MOTION_COLORS", "Parameter", "ReportImage",
    "build_report", "campbell_lines", "figure_png", "history_speeds",
    "nodal_diameter_angles",
    "plot_campbell", "plot_contact_forces", "plot_energy_by_diameter", "plot_friction_forces",
    "plot_gap_heatmap", "plot_gaps", "plot_interaction_diagram", "plot_modal_coordinates",
    "plot_nodal_diameter_diagram", "plot_spectrogram", "plot_stress", "plot_study_map",
    "plot_sweep", "plot_zzenf", "render_pair", "render_travelling_wave", "zzenf_points",
]
