"""Mode shapes with pyvista off-screen: valid, non-blank images of the expected size for line
(beam) and triangle (continuum) plot data, nodal diameters where cos/sin(k theta) vanish, and a
looping GIF of the travelling wave."""

from __future__ import annotations

import dataclasses
import io
import signal
import subprocess

import numpy as np
import pytest
from PIL import Image

import post
from post import shapes
from tests.post.synthetic import R_C, K, make_casing


def _check_render(img, shape):
    assert img.dtype == np.uint8 and img.shape == shape
    assert img.std() > 15  # white background, grey outline, coloured structure
    rgb = img.astype(int)
    coloured = (np.abs(rgb[..., 0] - rgb[..., 1]) + np.abs(rgb[..., 1] - rgb[..., 2])) > 60
    assert coloured.mean() > 0.005  # the magnitude colouring is there
    return coloured


def test_nodal_diameters_of_a_cos_sin_pair(casing, disk):
    # zeros of cos(k theta): theta = pi / (2k) + m pi / k; of sin(k theta): theta = m pi / k
    m = np.arange(K)
    for modes in (casing, disk):
        expected = np.pi / (2 * K) + m * np.pi / K
        assert post.nodal_diameter_angles(modes, 0) == pytest.approx(expected)
        assert post.nodal_diameter_angles(modes, 1) == pytest.approx(m * np.pi / K, abs=1e-9)


@pytest.mark.parametrize("phase", [0.1, 0.5, -1.0])
def test_nodal_diameters_follow_a_turned_pair(phase):
    # cos(k (theta - phase)) vanishes at phase + pi / (2k) + m pi / k (mod pi)
    expected = np.sort(np.mod(phase + np.pi / (2 * K) + np.arange(K) * np.pi / K, np.pi))
    got = post.nodal_diameter_angles(make_casing(phase=phase), 0)
    assert got == pytest.approx(expected, abs=1e-9)


@pytest.mark.slow
def test_render_pair_lines(casing, disk):
    for modes in (casing, disk):
        img = post.render_pair(modes, window_size=(800, 400))
        coloured = _check_render(img, (400, 800, 3))
        # both modes drawn: colour in each half
        assert coloured[:, :400].mean() > 0.005 and coloured[:, 400:].mean() > 0.005


def _annulus(n_theta=48, radii=(R_C - 0.005, R_C + 0.005, R_C + 0.015), quadratic=False):
    """A triangulated annulus (3- or 6-node triangles) carrying the ring's cos/sin pair."""
    theta = 2 * np.pi * np.arange(n_theta) / n_theta
    rings = [np.column_stack([r * np.cos(theta), r * np.sin(theta)]) for r in radii]
    points = np.vstack(rings)
    tri = []
    for a in range(len(radii) - 1):
        for i in range(n_theta):
            j = (i + 1) % n_theta
            p, q, r, s = a * n_theta + i, a * n_theta + j, (a + 1) * n_theta + i, \
                (a + 1) * n_theta + j
            tri += [(p, q, s), (p, s, r)]
    cells = np.array(tri)
    if quadratic:  # midside nodes appended (unused by the drawing, present in the data)
        mids = points[cells[:, [0, 1, 2]]].mean(axis=1)
        base = len(points)
        points = np.vstack([points, mids, mids, mids])
        extra = base + np.arange(len(cells))
        cells = np.column_stack([cells, extra, extra + len(cells), extra + 2 * len(cells)])
    th = np.arctan2(points[:, 1], points[:, 0])
    ur = [np.cos(K * th), np.sin(K * th)]
    ut = [-np.sin(K * th) / K, np.cos(K * th) / K]
    pair = np.stack([np.column_stack([r * np.cos(th) - t * np.sin(th),
                                      r * np.sin(th) + t * np.cos(th)])
                     for r, t in zip(ur, ut, strict=True)], axis=-1) * 1e-3
    return points, cells, pair


@pytest.mark.slow
@pytest.mark.parametrize("quadratic", [False, True])
def test_render_pair_triangles(casing, quadratic):
    points, cells, pair = _annulus(quadratic=quadratic)
    fem = dataclasses.replace(casing, model="fem", points=points, cells=cells,
                              pair_displacement=pair)
    img = post.render_pair(fem, window_size=(600, 300))
    _check_render(img, (300, 600, 3))
    assert post.nodal_diameter_angles(fem, 0) == pytest.approx(
        np.pi / (2 * K) + np.arange(K) * np.pi / K)


def test_bad_plot_data_is_refused(casing):
    quads = dataclasses.replace(casing, cells=np.zeros((3, 4), dtype=int))
    with pytest.raises(ValueError, match="vertices"):
        post.render_pair(quads)
    still = dataclasses.replace(casing, pair_displacement=np.zeros_like(casing.pair_displacement))
    with pytest.raises(ValueError, match="zero"):
        post.render_pair(still)


@pytest.mark.slow
def test_travelling_wave_gif(disk, casing):
    for modes in (disk, casing):
        data = post.render_travelling_wave(modes, frames=12, window_size=(240, 240))
        assert data[:6] in (b"GIF87a", b"GIF89a")
        assert len(data) < 400_000  # small enough to embed
        gif = Image.open(io.BytesIO(data))
        assert gif.n_frames == 12 and gif.size == (240, 240)
        assert gif.info.get("loop") == 0  # loops forever
        frames = []
        for i in range(gif.n_frames):
            gif.seek(i)
            frames.append(np.asarray(gif.convert("RGB"), dtype=float))
        for f in frames:
            assert f.std() > 15
        # the wave moves: a quarter period (3 frames) later the picture differs, and after
        # one full period it would be back (frame 0 vs the frame after the last is frame 0)
        assert np.abs(frames[0] - frames[3]).mean() > 1.0
        assert np.abs(frames[1] - frames[0]).mean() > 0.1


@pytest.mark.fem
@pytest.mark.slow
def test_rendering_survives_dolfinx_in_the_process(casing):
    # VTK aborts in std::regex once Debian's dolfinx is loaded in its process (post/shapes.py
    # docstring): rendering must run in its own process whatever the caller imported
    pytest.importorskip("dolfinx")
    img = post.render_pair(casing, window_size=(400, 200))
    _check_render(img, (200, 400, 3))


def test_a_failing_render_is_one_clear_error(casing):
    # the worker's own error, not a hang or a silent blank image
    with pytest.raises(RuntimeError, match="rendering the casing pair failed.*TypeError"):
        post.render_pair(casing, amplification="large")


def test_a_silent_crash_of_the_worker_says_what_is_missing(casing, monkeypatch):
    # VTK without an off-screen OpenGL library dies of SIGSEGV without a word (post/shapes.py)
    crash = subprocess.CompletedProcess([], -signal.SIGSEGV, b"", b"")
    monkeypatch.setattr(shapes.subprocess, "run", lambda *args, **kwargs: crash)
    monkeypatch.setattr(shapes, "_missing_offscreen_gl",
                        lambda: "no off-screen OpenGL library (libEGL.so.1)")
    with pytest.raises(RuntimeError, match=r"^rendering the casing pair failed \(killed by signal "
                       r"SIGSEGV\): no off-screen OpenGL library \(libEGL\.so\.1\) on this "
                       r"system; run tools/setup\.sh \(Debian: apt-get install libegl1 "
                       r"libegl-mesa0\)$"):
        post.render_pair(casing)
    # with the library there, the signal alone (not "exit -11", nor a dangling colon)
    monkeypatch.setattr(shapes, "_missing_offscreen_gl", lambda: None)
    with pytest.raises(RuntimeError, match=r"^rendering the casing pair failed \(killed by signal "
                       r"SIGSEGV\)$"):
        post.render_pair(casing)
