"""Mode shapes with pyvista, off-screen: still images of a retained pair and a GIF of its
travelling wave.

A structure's plot data come from :class:`rom.StructureModes`: ``points`` (p, 2), ``cells``
(lines of 2 vertices for the beam model, triangles of 3 or 6 for the continuum; only the
corners of a 6-node triangle are drawn) and ``pair_displacement`` (p, 2, 2) [point, x/y, mode].
The travelling wave is u(t) = u_1 cos(omega t) + u_2 sin(omega t); over one period it turns by
2 pi / k, one wavelength.

The displacement is magnified so that its largest value is ``amplification`` times the
structure's outer radius; the colour is |u| / max |u| over the pair.

VTK runs in a fresh Python process (``python -m post._render``), never in the caller's: the
VTK wheels and Debian's dolfinx do not share a process (once dolfinx's C++ libraries are
loaded, VTK aborts in its std::regex code while laying out a scalar bar), and the driver or a
test session may well have imported dolfinx. Only the plot data cross, pickled through the
worker's stdin and stdout.

VTK's wheel loads its OpenGL library itself when a plotter opens a window: off-screen, libEGL.so.1
with a driver (Mesa's), else libOSMesa. Without either the worker dies of SIGSEGV without a word
(VTK's warnings are silenced while the plotter is made); the error then says what is missing.
"""

from __future__ import annotations

import ctypes
import functools
import io
import pickle
import signal
import subprocess
import sys
from dataclasses import dataclass

import numpy as np

from rom import StructureModes

__all__ = ["nodal_diameter_angles", "render_pair", "render_travelling_wave"]

_TITLES = {"disk": "bladed disk", "casing": "casing"}
_LINE_WIDTH = 4.0
_CMAP = "viridis"
_EGL_EXTENSIONS = 0x3055  # eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS): the client extensions


@dataclass(frozen=True)
class _Shape:
    """What a picture of a pair needs (the part of StructureModes sent to the worker)."""

    name: str
    k: int
    omega: np.ndarray
    points: np.ndarray
    cells: np.ndarray
    pair_displacement: np.ndarray

    @classmethod
    def of(cls, modes: StructureModes) -> _Shape:
        v = modes.cells.shape[1] if modes.cells.ndim == 2 else 0
        if v not in (2, 3, 6):
            raise ValueError(f"{modes.name}: cells must have 2 (lines), 3 or 6 (triangles) "
                             f"vertices, got shape {modes.cells.shape}")
        if not np.any(modes.pair_displacement):
            raise ValueError(f"{modes.name}: the pair's plot displacement is zero everywhere")
        return cls(modes.name, int(modes.k), np.asarray(modes.omega), modes.points,
                   modes.cells, modes.pair_displacement)


def _in_worker(name: str, shape: _Shape, **kwargs):
    """Run ``_render_<name>(shape, **kwargs)`` in a fresh process and return its result."""
    job = pickle.dumps((name, shape, kwargs), protocol=pickle.HIGHEST_PROTOCOL)
    proc = subprocess.run([sys.executable, "-m", "post._render"], input=job,
                          capture_output=True, check=False)
    if proc.returncode != 0:
        rc = proc.returncode
        status = f"killed by signal {_signal_name(-rc)}" if rc < 0 else f"exit {rc}"
        what = f"rendering the {shape.name} {name.replace('_', ' ')} failed ({status})"
        missing = _missing_offscreen_gl() if rc < 0 else None
        if missing:
            raise RuntimeError(f"{what}: {missing} on this system; run tools/setup.sh "
                               "(Debian: apt-get install libegl1 libegl-mesa0)")
        tail = proc.stderr.decode(errors="replace").strip().splitlines()[-3:]
        raise RuntimeError(what + (": " + " | ".join(tail) if tail else ""))
    return pickle.loads(proc.stdout)


def _signal_name(number: int) -> str:
    try:
        return signal.Signals(number).name
    except ValueError:
        return str(number)


@functools.cache
def _missing_offscreen_gl() -> str | None:
    """What VTK lacks to render off-screen here (one line), or None when it has EGL or OSMesa.

    EGL counts when libEGL.so.1 loads and offers the device platform VTK asks for, which it
    does only with a driver behind it (libglvnd's libEGL alone offers nothing).
    """
    try:
        ctypes.CDLL("libOSMesa.so.8")
        return None
    except OSError:
        pass
    try:
        egl = ctypes.CDLL("libEGL.so.1")
    except OSError:
        return "no off-screen OpenGL library (libEGL.so.1)"
    egl.eglQueryString.restype = ctypes.c_char_p
    egl.eglQueryString.argtypes = [ctypes.c_void_p, ctypes.c_int]
    if b"EGL_EXT_platform_device" not in (egl.eglQueryString(None, _EGL_EXTENSIONS) or b""):
        return "no EGL driver behind libEGL.so.1 (Mesa's libEGL_mesa.so.0)"
    return None


def _run_job(job: bytes) -> bytes:
    """The worker's side of :func:`_in_worker` (``post._render``)."""
    name, shape, kwargs = pickle.loads(job)
    if name not in ("pair", "travelling_wave"):
        raise ValueError(f"unknown rendering job {name!r}")
    result = globals()[f"_render_{name}"](shape, **kwargs)
    return pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL)


def _pv():
    import pyvista as pv

    pv.OFF_SCREEN = True
    return pv


def _polydata(points: np.ndarray, cells: np.ndarray):
    pv = _pv()
    pts = np.column_stack([points, np.zeros(len(points))])
    v = cells.shape[1]
    if v == 2:
        return pv.PolyData(pts, lines=np.column_stack([np.full(len(cells), 2), cells]).ravel())
    if v in (3, 6):
        corners = cells[:, :3]
        return pv.PolyData(pts, faces=np.column_stack([np.full(len(cells), 3), corners]).ravel())
    raise ValueError(f"cells must have 2 (lines), 3 or 6 (triangles) vertices, got {v}")


def _outline(mesh):
    if mesh.n_lines:
        return mesh
    return mesh.extract_feature_edges(boundary_edges=True, feature_edges=False,
                                      manifold_edges=False, non_manifold_edges=False)


def nodal_diameter_angles(modes: StructureModes | _Shape, mode: int) -> np.ndarray:
    """Angles (rad, in [0, pi)) of the k nodal diameters of one mode of the pair.

    The radial displacement of the outermost plot points (within 2% of the largest radius:
    the blade tips, the casing's outer line) is fitted by a cos(k theta) + b sin(k theta)
    (least squares); its zeros, theta = (phi + pi/2 + m pi) / k, are the nodal diameters.
    """
    x, u = modes.points, modes.pair_displacement[:, :, mode]
    r = np.hypot(x[:, 0], x[:, 1])
    keep = r >= 0.98 * r.max()
    theta = np.arctan2(x[keep, 1], x[keep, 0])
    radial = (u[keep, 0] * x[keep, 0] + u[keep, 1] * x[keep, 1]) / r[keep]
    basis = np.column_stack([np.cos(modes.k * theta), np.sin(modes.k * theta)])
    (a, b), *_ = np.linalg.lstsq(basis, radial, rcond=None)
    phi = np.arctan2(b, a)
    return np.sort(np.mod((phi + np.pi / 2 + np.pi * np.arange(modes.k)) / modes.k, np.pi))


def _scale(modes: _Shape, amplification: float) -> tuple[float, float]:
    """(magnification, max |u| of the pair before magnification)."""
    radius = float(np.hypot(modes.points[:, 0], modes.points[:, 1]).max())
    umax = float(np.linalg.norm(modes.pair_displacement, axis=1).max())
    return amplification * radius / umax, umax


def _add_structure(plotter, modes: _Shape, displacement: np.ndarray, *,
                   magnification: float, umax: float, nodal: np.ndarray | None,
                   scalar_bar: bool):
    pv = _pv()
    base = _polydata(modes.points, modes.cells)
    plotter.add_mesh(_outline(base), color="#9a9a9a", line_width=1.5)
    radius = float(np.hypot(modes.points[:, 0], modes.points[:, 1]).max())
    if nodal is not None:
        for a in nodal:
            d = 1.08 * radius * np.array([np.cos(a), np.sin(a), 0.0])
            plotter.add_mesh(pv.Line(-d, d), color="#444444", line_width=1.2, opacity=0.7)
    deformed = base.copy()
    deformed.points[:, :2] += magnification * displacement
    deformed["|u| / max|u|"] = np.linalg.norm(displacement, axis=1) / umax
    kw = {"line_width": _LINE_WIDTH} if base.n_lines else {"show_edges": False}
    kw["lighting"] = False  # flat colours: the colour is the colour map's, not shaded
    bar = {"title": "magnitude", "vertical": True, "position_x": 0.885,
           "position_y": 0.12, "height": 0.72, "width": 0.035, "n_labels": 3, "fmt": "%.1f",
           "title_font_size": 12, "label_font_size": 11, "color": "black"}
    plotter.add_mesh(deformed, scalars="|u| / max|u|", cmap=_CMAP, clim=(0.0, 1.0),
                     show_scalar_bar=scalar_bar, scalar_bar_args=bar, **kw)
    return deformed


def _frame_camera(plotter, radius: float, shift: float = 0.0) -> None:
    """Look down z at the structure, centred ``shift`` radii left of the view's centre."""
    plotter.view_xy()
    plotter.enable_parallel_projection()
    plotter.camera.focal_point = (shift * radius, 0.0, 0.0)
    plotter.camera.position = (shift * radius, 0.0, 10.0 * radius)
    plotter.camera.up = (0.0, 1.0, 0.0)
    plotter.camera.parallel_scale = 1.3 * radius
    plotter.camera_set = True


def render_pair(modes: StructureModes, *, amplification: float = 0.12,
                window_size: tuple[int, int] = (1100, 560)) -> np.ndarray:
    """Both modes of the retained pair side by side, deformed over the undeformed outline.

    Returns
    -------
    (height, width, 3) uint8 RGB image.
    """
    return _in_worker("pair", _Shape.of(modes), amplification=amplification,
                      window_size=window_size)


def _render_pair(modes: _Shape, *, amplification, window_size) -> np.ndarray:
    pv = _pv()
    magnification, umax = _scale(modes, amplification)
    radius = float(np.hypot(modes.points[:, 0], modes.points[:, 1]).max())
    with pv.vtk_verbosity("error"):  # VTK's X-display probe warns before it falls back
        plotter = pv.Plotter(off_screen=True, shape=(1, 2), window_size=list(window_size),
                             border=False)
    try:
        plotter.set_background("white")
        for m in range(2):
            plotter.subplot(0, m)
            _add_structure(plotter, modes, modes.pair_displacement[:, :, m],
                           magnification=magnification, umax=umax,
                           nodal=nodal_diameter_angles(modes, m), scalar_bar=(m == 1))
            w = modes.omega[m]
            plotter.add_text(f"{_TITLES[modes.name]}, k = {modes.k}, mode {m + 1}\n"
                             f"{w:.1f} rad/s ({w / (2 * np.pi):.2f} Hz)",
                             position="upper_left", font_size=11, color="black")
            _frame_camera(plotter, radius, shift=0.15)
        return np.asarray(plotter.screenshot(return_img=True))
    finally:
        plotter.close()


def render_travelling_wave(modes: StructureModes, *, frames: int = 24,
                           amplification: float = 0.12,
                           window_size: tuple[int, int] = (360, 360),
                           frame_duration: float = 0.08) -> bytes:
    """An animated GIF of u(t) = u_1 cos(omega t) + u_2 sin(omega t) over one period.

    Parameters
    ----------
    frames : number of frames over one period.
    frame_duration : s per frame.

    Returns
    -------
    The GIF file's bytes (loops forever).
    """
    return _in_worker("travelling_wave", _Shape.of(modes), frames=frames,
                      amplification=amplification, window_size=window_size,
                      frame_duration=frame_duration)


def _render_travelling_wave(modes: _Shape, *, frames, amplification, window_size,
                            frame_duration) -> bytes:
    import imageio.v3 as iio

    pv = _pv()
    magnification, umax = _scale(modes, amplification)
    radius = float(np.hypot(modes.points[:, 0], modes.points[:, 1]).max())
    u1, u2 = modes.pair_displacement[:, :, 0], modes.pair_displacement[:, :, 1]
    phases = 2 * np.pi * np.arange(frames) / frames
    with pv.vtk_verbosity("error"):
        plotter = pv.Plotter(off_screen=True, window_size=list(window_size), border=False)
    images = []
    try:
        plotter.set_background("white")
        deformed = _add_structure(plotter, modes, u1, magnification=magnification, umax=umax,
                                  nodal=None, scalar_bar=False)
        plotter.add_text(f"{_TITLES[modes.name]}, k = {modes.k}", position="upper_left",
                         font_size=10, color="black")
        _frame_camera(plotter, radius)
        rest = deformed.points.copy()
        rest[:, :2] -= magnification * u1
        for p in phases:
            u = u1 * np.cos(p) + u2 * np.sin(p)
            deformed.points = rest + np.column_stack([magnification * u, np.zeros(len(u))])
            deformed["|u| / max|u|"] = np.linalg.norm(u, axis=1) / umax
            plotter.render()
            images.append(np.asarray(plotter.screenshot(return_img=True)))
    finally:
        plotter.close()
    buf = io.BytesIO()
    iio.imwrite(buf, np.stack(images), extension=".gif",
                duration=int(round(1000 * frame_duration)), loop=0)
    return buf.getvalue()
