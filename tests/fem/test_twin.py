"""The 2D twin of the paper case (cases/paper-n22-k4-fem, the linked disk; docs/fem.md): its
disk family and the blade-tip pattern of its retained pair against the beam model, its casing
critical speeds against the paper, sector = full annulus on the linked mesh, and the linked
sector mesh's invariants."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("dolfinx")

from fem import Material, cyclic_modes  # noqa: E402
from meshing.geometry import blade_line  # noqa: E402
from meshing.mesh import casing_sector_mesh, disk_sector_mesh, full_mesh, rotation  # noqa: E402
from modalrub.loading import load_case  # noqa: E402
from modalrub.schema import LINKED_KEYS  # noqa: E402
from modalrub.stages import _modes_beam, geometry  # noqa: E402
from modalrub.stages._modes_fem import interface_operators  # noqa: E402
from tests.fem.checks import assert_sector_matches_full_annulus  # noqa: E402

pytestmark = pytest.mark.fem

CASES = Path(__file__).resolve().parents[2] / "cases"
# Legrand, Pierre, Cartraud, Lombard 2009: the casing's critical speeds Omega_ct =
# (omega_c + omega_bd) / k for N = 22 (quoted in docs/model.md section 2), rad/s
PAPER_CT = {3: 301.56, 4: 343.58, 5: 390.37}
DISK_KS = range(2, 11)


def _material(section):
    return Material(young=section.young, poisson=section.poisson, density=section.density,
                    width=section.width)


def _sector(case, scale=1.0):
    """The case's disk sector mesh (the mesh stage's sizes, times ``scale``)."""
    f = case.fem
    disk, _ = geometry(case)
    return disk_sector_mesh(disk, mesh_size=scale * f.disk_mesh_size,
                            blade_mesh_size=scale * f.blade_mesh_size, order=f.element_order,
                            corner_refinement=f.corner_refinement)


def _tips(pair, radial, tangential):
    """(2N, 2): a pair's blade-tip pattern, [radial at the N tips; tangential at the N tips]."""
    return np.vstack([radial @ pair, tangential @ pair])


def _tip_ratio(tips):
    """Radial / tangential amplitude of a tip pattern over both pair members (the pattern's
    peak ratio for a pure k-harmonic; docs/scripts/calibrate_fem.py, tip_ratio)."""
    n = len(tips) // 2
    return float(np.sqrt((tips[:n] ** 2).sum() / (tips[n:] ** 2).sum()))


@pytest.fixture(scope="module")
def twin():
    return load_case(CASES / "paper-n22-k4-fem")


@pytest.fixture(scope="module")
def beam_disk():
    """The beam model of cases/paper-n22-k4 (the paper's 1D model with its root springs
    calibrated to the paper's critical speeds, docs/calibration.md), computed live."""
    return _modes_beam.compute(load_case(CASES / "paper-n22-k4"))[0]


@pytest.fixture(scope="module")
def twin_sector(twin):
    return _sector(twin)


@pytest.fixture(scope="module")
def twin_modes(twin, twin_sector):
    """The disk's cyclic solve, k = 2 .. 10, at the case's mesh, the case's k retained."""
    return cyclic_modes(twin_sector, material=_material(twin.disk), ks=DISK_KS,
                        k=twin.model.nodal_diameter, clamp="hub")


@pytest.fixture(scope="module")
def twin_disk(twin_modes):
    """Lowest disk frequency by nodal diameter, k = 2 .. 10 (rad/s)."""
    return dict(zip(twin_modes.ks.tolist(), twin_modes.omega[:, 0], strict=True))


@pytest.fixture(scope="module")
def twin_casing(twin):
    """The FEM casing's lowest frequency for k = 3, 4, 5 at the case's mesh (rad/s)."""
    f = twin.fem
    _, casing = geometry(twin)
    mesh = casing_sector_mesh(casing, n_sectors=f.casing_sectors, mesh_size=f.casing_mesh_size,
                              order=f.element_order)
    res = cyclic_modes(mesh, material=_material(twin.casing), ks=sorted(PAPER_CT), k=4)
    return dict(zip(res.ks.tolist(), res.omega[:, 0], strict=True))


def test_disk_follows_the_beam_model(twin_disk, beam_disk):
    # the twin's linked disk was fitted to the beam model (docs/scripts/calibrate_fem.py)
    err = {k: twin_disk[k] / beam_disk.frequency(k) - 1 for k in DISK_KS}
    assert all(abs(e) < 0.03 for e in err.values()), err


def test_tip_pattern_follows_the_beam_model(twin, twin_sector, twin_modes, beam_disk):
    """The retained k = 4 pair's blade-tip pattern: the radial / tangential ratio (the
    curvature coupling that drives the interaction) within 10% of the beam model's, and the
    two pairs' tip vectors alike (MAC >= 0.95)."""
    k = twin.model.nodal_diameter
    assert twin_modes.k == beam_disk.k == k
    full = full_mesh(twin_sector)
    theta = 2 * np.pi * np.arange(twin.disk.n_blades) / twin.disk.n_blades
    ops = interface_operators(full.groups["tips"], theta, 2 * len(full.points))
    fem = _tips(twin_modes.pair, *ops)
    beam = _tips(beam_disk.pair, beam_disk.radial_op, beam_disk.tangential_op)
    ratio = {"beam": _tip_ratio(beam), "fem": _tip_ratio(fem)}
    assert abs(ratio["fem"] / ratio["beam"] - 1) < 0.10, ratio
    # MAC of the pairs, whatever their orientation within each pair: the squared cosines of
    # the principal angles between the two tip subspaces (for cos / sin couples, the MAC of
    # mode 1 with mode 1 and of mode 2 with mode 2 once both pairs are oriented alike)
    qb, qf = np.linalg.qr(beam)[0], np.linalg.qr(fem)[0]
    mac = np.linalg.svd(qb.T @ qf, compute_uv=False) ** 2
    assert mac.min() >= 0.95, (mac, ratio)
    # the tangential part dominates the tip vectors (ratio ~0.08), so the MAC hardly sees the
    # radial part: with the radial pattern's sign reversed it would still be ~0.97. The
    # direction of the curvature coupling is checked apart: radial and tangential in phase
    # alike (the correlation trace(R^T T) of the pair is invariant under its rotation)
    n = twin.disk.n_blades
    phase = {name: np.trace(v[:n].T @ v[n:]) for name, v in (("beam", beam), ("fem", fem))}
    assert np.sign(phase["fem"]) == np.sign(phase["beam"]) != 0, phase


def test_casing_critical_speeds_match_the_paper(twin_disk, twin_casing):
    # the FEM casing with the FEM disk: each model's own frequency tables
    ct = {k: (twin_casing[k] + twin_disk[k]) / k for k in PAPER_CT}
    err = {k: ct[k] / PAPER_CT[k] - 1 for k in PAPER_CT}
    assert all(abs(e) < 0.01 for e in err.values()), (ct, err)


def test_sector_equals_full_annulus_linked(twin):
    """fem.cyclic_modes against fem.full_annulus_modes on the same linked sector mesh (coarse:
    the case's sizes times 2), as tests/fem/test_modes.py does for the solid annulus."""
    sector = _sector(twin, scale=2.0)
    mat, ks = _material(twin.disk), range(1, 11)
    assert_sector_matches_full_annulus(sector, mat, ks, "hub")


def _p2_area(mesh):
    """Area of each 6-node triangle through its isoparametric map (det J is quadratic: the
    3-point rule is exact), so that the curved P2 edges count."""
    quad = ((1 / 6, 1 / 6), (2 / 3, 1 / 6), (1 / 6, 2 / 3))
    x = mesh.points[mesh.cells]  # (c, 6, 2), gmsh order: corners 0 1 2, mid-edges 01 12 20
    area = np.zeros(len(mesh.cells))
    for s, t in quad:
        r = 1 - s - t
        ds = np.array([1 - 4 * r, 4 * s - 1, 0.0, 4 * (r - s), 4 * t, -4 * t])
        dt = np.array([1 - 4 * r, 0.0, 4 * t - 1, -4 * s, 4 * s, 4 * (r - t)])
        js, jt = np.einsum("i,cij->cj", ds, x), np.einsum("i,cij->cj", dt, x)
        area += (js[:, 0] * jt[:, 1] - js[:, 1] * jt[:, 0]) / 6
    return area


def _strip(r1, r2, width):
    """Area of the strip of ``width`` along one side of a radial line (0 <= y <= width,
    x > 0) between the circles r1 < r2. In polar form the strip at radius r spans the angle
    asin(width / r), so the area is int_{r1}^{r2} r asin(width / r) dr, whose antiderivative
    is (r^2 asin(width / r) + width sqrt(r^2 - width^2)) / 2 (differentiate: the two
    asin' terms cancel)."""
    F = lambda r: 0.5 * (r**2 * math.asin(width / r) + width * math.sqrt(r**2 - width**2))  # noqa: E731
    return F(r2) - F(r1)


def test_strip_area_closed_form():
    # _strip against a direct integration in Cartesian coordinates: the strip 0 <= y <= w
    # between the circles is int_0^w (sqrt(r2^2 - y^2) - sqrt(r1^2 - y^2)) dy
    r1, r2, w = 0.16, 0.27, 0.0016
    y = np.linspace(0.0, w, 20001)
    f = np.sqrt(r2**2 - y**2) - np.sqrt(r1**2 - y**2)
    direct = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(y)))
    assert _strip(r1, r2, w) == pytest.approx(direct, rel=1e-10)


def test_linked_sector_mesh(twin, twin_sector):
    disk, _ = geometry(twin)
    mesh, a = twin_sector, disk.sector_angle
    rh, rr = disk.hub_radius, disk.root_radius
    rp = rr - disk.platform_thickness  # the platform's underside
    half, tl = disk.shank_thickness / 2, disk.link_thickness
    lo, hi = disk.link_radius - tl / 2, disk.link_radius + tl / 2
    gamma = math.asin(disk.platform_width / (2 * rr))
    beta = math.asin(disk.shank_spacing / (2 * rr))
    pts = mesh.points
    r, theta = np.hypot(*pts.T), np.arctan2(pts[:, 1], pts[:, 0])
    left, right = mesh.groups["left_cut"], mesh.groups["right_cut"]

    # the cuts: radial segments through the link only (its full thickness), paired by a
    np.testing.assert_allclose(pts[right], pts[left] @ rotation(a).T, atol=1e-12)
    np.testing.assert_allclose([r[left].min(), r[left].max()], [lo, hi], rtol=1e-12)
    assert np.ptp(theta[left]) < 1e-12
    mid = float(theta[left][0]) + a / 2  # the platform's middle: half a sector from each cut

    # the hub group: on the hub circle, across the two shanks' feet only (corner to corner)
    hub = mesh.groups["hub"]
    np.testing.assert_allclose(r[hub], rh, rtol=1e-12)
    assert r.min() > rh * (1 - 1e-12)  # nothing below the hub
    for side in (-1.0, 1.0):
        axis = mid + side * beta
        foot = hub[np.cos(theta[hub] - axis) > np.cos(beta)]  # the nodes nearer this axis
        assert len(foot) >= 3
        across = rh * np.sin(theta[foot] - axis)  # distance from the shank's centre line
        np.testing.assert_allclose([across.min(), across.max()], [-half, half], atol=1e-12)
    assert len(hub) == 2 * len(foot)  # the two feet alike, and nothing else on the hub

    # area = two shanks + platform + two legs + two half links + blade, closed forms:
    # - shank: the strip of half-width t_s / 2 about its radial centre line, hub to the
    #   platform's underside, 2 _strip(r_h, r_p, t_s / 2);
    # - platform: the annular sector r_p <= r <= R_r, |theta - mid| <= gamma;
    # - leg: the strip of width t_l inside the platform's radial end line, from the link's
    #   inner circle to the platform's underside, _strip(lo, r_p, t_l);
    # - half link: the annular sector lo <= r <= hi from the end line (mid +- gamma) to the cut
    #   (mid +- a / 2), the leg's part of it counted with the leg;
    # - blade: h_b times the arc length of the reference line, root to tip (tests/fem/
    #   test_mesh.py), plus the sliver between the root circle (the platform's top) and the
    #   normal to the line at its root point, h_b^3 / (24 R_r) (the circle falls
    #   s^2 / (2 R_r) below that normal).
    parts = {"shanks": 2 * 2 * _strip(rh, rp, half),
             "platform": gamma * (rr**2 - rp**2),
             "legs": 2 * _strip(lo, rp, tl),
             "links": 2 * 0.5 * (a / 2 - gamma) * (hi**2 - lo**2)}
    line = blade_line(disk, np.linspace(0.0, 1.0, 20001))
    length = np.linalg.norm(np.diff(line, axis=0), axis=1).sum()
    parts["blade"] = disk.blade_thickness * length + disk.blade_thickness**3 / (24 * rr)
    area = _p2_area(mesh)
    assert np.all(area < 0) or np.all(area > 0)  # one orientation, no inverted element
    # the P2 edges follow circles and the blade splines to ~1e-6 of the area; the links are
    # ~1.5% of it, so 5e-6 checks them to better than 0.05%
    expected = sum(parts.values())
    assert abs(np.abs(area).sum() - expected) < 5e-6 * expected, (np.abs(area).sum(), parts)


def test_twin_has_the_beam_case_blades(twin):
    beam = load_case(CASES / "paper-n22-k4")
    fem_only = {"hub_radius", "poisson", *LINKED_KEYS}
    for field in dataclasses.fields(beam.disk):
        if field.name not in fem_only:
            assert getattr(twin.disk, field.name) == getattr(beam.disk, field.name), field.name
    assert twin.casing == dataclasses.replace(beam.casing, poisson=twin.casing.poisson)
    assert geometry(twin)[0].linked
