"""Results as ParaView files: the retained pairs' shapes and the blade-tip gaps over time.

- ``<structure>-pair.vtu``: the structure's plot mesh (the beam model's lines, the continuum's
  triangles) at rest, with the two retained modes' displacements as point vectors
  ``mode_1``, ``mode_2`` (m per unit modal coordinate; ParaView's "Warp By Vector" draws a
  shape);
- ``tips-XXX.pvd`` with ``tips-XXX/frame-NNNN.vtu``: for one swept speed, the N blade tips
  in the fixed frame at each kept output time (angle Omega t + theta_j, radius R_b), with the
  point data ``gap`` (m), ``normal_force`` and ``friction_force`` (N) of that time: a time
  series that ParaView plays (File > Open the .pvd).

Written with meshio (VTU XML) and a PVD collection; nothing here solves.
"""

from __future__ import annotations

from pathlib import Path
from xml.sax.saxutils import quoteattr

import meshio
import numpy as np

from contact import SimulationResult
from rom.modes import StructureModes

__all__ = ["write_pair", "write_tip_series"]

_CELL_TYPES = {2: "line", 3: "triangle", 6: "triangle6"}


def _xyz(points2: np.ndarray) -> np.ndarray:
    return np.column_stack([points2, np.zeros(len(points2))])


def write_pair(path: str | Path, modes: StructureModes) -> Path:
    """The structure's plot mesh with the pair's displacements (module docstring)."""
    path = Path(path)
    kind = _CELL_TYPES.get(modes.cells.shape[1])
    if kind is None:
        raise ValueError(f"{modes.name}: plot cells of {modes.cells.shape[1]} points are not "
                         "lines or triangles")
    disp = modes.pair_displacement  # (p, 2, 2): point, x/y, mode
    mesh = meshio.Mesh(_xyz(modes.points), [(kind, modes.cells.astype(np.int64))],
                       point_data={f"mode_{i + 1}": _xyz(disp[:, :, i]) for i in range(2)})
    path.parent.mkdir(parents=True, exist_ok=True)
    meshio.write(path, mesh, file_format="vtu")
    return path


def write_tip_series(path: str | Path, run: SimulationResult, *, tip_radius: float,
                     frames: int = 200) -> Path:
    """The blade tips over time: a PVD collection of VTU frames (module docstring).

    ``frames`` output times, equally spaced over the run (every output if it has fewer).
    """
    path = Path(path)
    folder = path.with_suffix("")
    folder.mkdir(parents=True, exist_ok=True)
    n = run.time.size
    keep = np.unique(np.linspace(0, n - 1, min(frames, n)).round().astype(int))
    vertices = [("vertex", np.arange(run.n_blades, dtype=np.int64)[:, None])]
    entries = []
    for f, i in enumerate(keep):
        beta = run.omega * run.time[i] + run.blade_angles
        points = _xyz(tip_radius * np.column_stack([np.cos(beta), np.sin(beta)]))
        mesh = meshio.Mesh(points, vertices, point_data={
            "gap": run.gap[i], "normal_force": run.normal_force[i],
            "friction_force": run.tangential_force[i]})
        frame = folder / f"frame-{f:04d}.vtu"
        meshio.write(frame, mesh, file_format="vtu")
        entries.append((float(run.time[i]), frame.relative_to(path.parent)))
    lines = ['<?xml version="1.0"?>',
             '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "  <Collection>"]
    lines += [f'    <DataSet timestep="{t!r}" part="0" file={quoteattr(str(p))}/>'
              for t, p in entries]
    lines += ["  </Collection>", "</VTKFile>", ""]
    path.write_text("\n".join(lines), encoding="utf-8")
    return path
