"""The FEM path through the pipeline: the mesh and modes stages on the paper case, coarse."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("dolfinx")

from modalrub.loading import load_case  # noqa: E402
from modalrub.stages import mesh as mesh_stage  # noqa: E402
from modalrub.stages import modes as modes_stage  # noqa: E402
from modalrub.stages._modes_fem import face_interpolation  # noqa: E402
from rom import read_modes  # noqa: E402
from rom.build import reduced_interface  # noqa: E402

pytestmark = pytest.mark.fem

CASE = Path(__file__).resolve().parents[2] / "cases" / "paper-n22-k4-fem"


@pytest.fixture(scope="module")
def coarse_case(tmp_path_factory):
    case = load_case(CASE)
    fem = dataclasses.replace(case.fem, disk_mesh_size=0.03, blade_mesh_size=0.01)
    path = tmp_path_factory.mktemp("fem-case") / "case.toml"
    return case.replace(path=path, fem=fem)


@pytest.fixture(scope="module")
def summary(coarse_case):
    frag = mesh_stage.run(coarse_case)
    frag.update(modes_stage.run(coarse_case))
    return frag


def test_files_and_summary(coarse_case, summary):
    for path in mesh_stage.outputs(coarse_case) + modes_stage.outputs(coarse_case):
        assert path.is_file()
    assert not list(coarse_case.out.rglob("*.tmp"))
    assert summary["model"] == "fem"
    k = coarse_case.model.nodal_diameter
    assert sorted(summary["frequencies"]["disk"], key=int) == [str(i) for i in range(1, 11)]
    assert sorted(summary["frequencies"]["casing"], key=int) == [str(i) for i in range(2, 11)]
    # headline: the casing's k = 4 frequency is the thin ring's (docs/model.md 2: 876.6 rad/s)
    c = coarse_case.casing
    ring = math.sqrt(c.young * c.thickness**2 / 12 / (c.density * c.radius**4)) * k * (
        k * k - 1) / math.sqrt(k * k + 1)
    assert summary["omega_c"] == pytest.approx(ring, rel=0.01)
    assert summary["critical_speed_analytic"] == pytest.approx(
        (summary["omega_c"] + summary["omega_bd"]) / k)


def test_modes_files_feed_the_rom(coarse_case, summary):
    disk, casing = (read_modes(p) for p in modes_stage.outputs(coarse_case))
    n = coarse_case.disk.n_blades
    assert disk.model == casing.model == "fem"
    assert disk.angles.shape == (n,) and disk.interpolation == "points"
    assert casing.angles.shape == (coarse_case.fem.casing_interface_points,)
    assert casing.interpolation == "fourier"
    assert casing.radius == pytest.approx(coarse_case.casing.radius
                                          - coarse_case.casing.thickness / 2)
    for m in (disk, casing):
        np.testing.assert_allclose(m.pair.T @ m.mass @ m.pair, np.eye(2), atol=1e-9)
        # the plot data are the pair itself on the full mesh's nodes
        np.testing.assert_array_equal(m.pair_displacement.reshape(-1, 2), m.pair)
    rom = reduced_interface(disk, casing)
    assert rom.model == "fem" and rom.k == coarse_case.model.nodal_diameter
    assert rom.info["disk.fit_residual"] < 1e-9  # tip samples of a cyclic mode: exact
    assert rom.info["casing.fit_residual"] < 1e-5  # interpolated between P2 face nodes


def test_the_casing_pair_carries_the_thin_ring_stress_and_rotation(coarse_case, summary):
    # the k-diameter ring mode v = A cos k theta is inextensional: its outer fibres carry
    # sigma = E c (k^2 - 1) A / R^2 and its sections turn by psi = (k - 1/k) A / R
    # (docs/model.md 3.5); the 2D model's von Mises stress and rotation at the boundary
    # vertices, per metre of the pair's largest radial displacement at the contact face
    from fem.stress import von_mises

    disk, casing = (read_modes(p) for p in modes_stage.outputs(coarse_case))
    c, k = coarse_case.casing, coarse_case.model.nodal_diameter
    for m in (disk, casing):
        assert m.stress_op.shape == (3 * m.stress_angles.size, m.ndof)
        assert m.rotation_op.shape == (m.rotation_angles.size, m.ndof)
    amplitude = np.abs(casing.radial_op @ casing.pair[:, 0]).max()
    stress = von_mises(casing.stress_op @ casing.pair[:, 0]).max() / amplitude
    rotation = np.abs(casing.rotation_op @ casing.pair[:, 0]).max() / amplitude
    ring = c.young * (c.thickness / 2) * (k**2 - 1) / c.radius**2
    assert stress / ring == pytest.approx(1.0, abs=0.02)
    assert rotation * c.radius / (k - 1 / k) == pytest.approx(1.0, abs=0.02)
    # the disk's points are on its blades, one element above the root and out to the tip
    d = coarse_case.disk
    r = disk.stress_radii
    root = d.tip_radius - d.blade_length
    assert r.min() >= root + coarse_case.fem.blade_mesh_size - 1e-12
    assert r.max() > d.tip_radius - 0.01
    # the blades' bending: the disk pair's largest stress is near their roots
    vm = von_mises(disk.stress_op @ disk.pair[:, 0])
    assert r[np.argmax(vm)] < root + 0.25 * d.blade_length


def test_face_interpolation_reproduces_quadratics():
    """Edge shape functions reproduce polynomials of their degree in the edge coordinate."""
    n = 12
    t = 2 * np.pi * np.arange(2 * n) / (2 * n)
    pts = np.stack([np.cos(t), np.sin(t)], 1)
    cells = np.array([[2 * i, (2 * i + 2) % (2 * n), 2 * i, 2 * i + 1, 2 * i + 1, 2 * i + 1]
                      for i in range(n)])  # only the corner/face roles matter here
    W = face_interpolation(pts, cells, np.arange(2 * n), np.linspace(0.05, 6.2, 40))
    np.testing.assert_allclose(W.sum(axis=1), 1.0, atol=1e-14)
    # on each edge the field f = (t - t0)^2 is reproduced exactly
    edge = 2 * np.pi / n
    angles = np.linspace(0.05, 6.2, 40)
    t0 = np.floor(angles / edge) * edge
    f_nodes = lambda a0: np.mod(t - a0, 2 * np.pi) ** 2  # noqa: E731
    got = np.array([W[i] @ f_nodes(t0[i]) for i in range(40)]).ravel()
    np.testing.assert_allclose(got, (angles - t0) ** 2, atol=1e-12)


@pytest.mark.slow
def test_full_annulus_route_gives_the_same_modes(coarse_case, summary):
    """fem.sector = false: the same meshes solved as full annuli (the check of the sector
    route, docs/model.md 3.2), through the same backend."""
    from modalrub.stages import _modes_fem

    full_case = coarse_case.replace(fem=dataclasses.replace(coarse_case.fem, sector=False))
    disk, casing = _modes_fem.compute(full_case)
    for name, modes in (("disk", disk), ("casing", casing)):
        table = summary["frequencies"][name]
        np.testing.assert_allclose(modes.frequencies, [table[str(int(k))] for k in modes.ks],
                                   rtol=1e-6)
        assert "full annulus" in modes.info["solver"]
        np.testing.assert_allclose(modes.pair.T @ modes.mass @ modes.pair, np.eye(2),
                                   atol=1e-9)


def test_casing_sectors_bound_the_nodal_diameters(coarse_case):
    from modalrub.errors import CaseError

    bad = coarse_case.replace(fem=dataclasses.replace(coarse_case.fem, casing_sectors=16))
    with pytest.raises(CaseError, match="model.casing_max_k"):
        mesh_stage.build(bad)


@pytest.mark.parametrize("kind", ["craig-bampton", "family", "cutoff", "auto"])
def test_richer_bases_through_the_stages(kind, tmp_path):
    # the modes stage stores the set each basis needs, the rom stage cuts it by the rules of
    # rom.bases (docs/fem.md, richer bases): invariants of what reaches the integrator; the
    # default "auto" is Craig-Bampton on the 2D model
    basis = "craig-bampton" if kind == "auto" else kind
    from modalrub.stages import rom as rom_stage
    from rom.bases import family_diameters

    case = load_case(CASE)
    fem = dataclasses.replace(case.fem, disk_mesh_size=0.04, blade_mesh_size=0.02,
                              casing_mesh_size=0.02)
    top = 3000.0
    r = dataclasses.replace(case.rom, basis=kind, max_frequency=top,
                            casing_max_frequency=2e4)
    case = case.replace(path=tmp_path / "case.toml", fem=fem, rom=r)
    mesh_stage.run(case)
    modes_stage.run(case)
    disk, casing = (read_modes(p) for p in modes_stage.outputs(case))
    face = rom_stage.interface(case)
    assert face.basis == basis
    n = case.disk.n_blades
    for modes, part in ((disk, face.disk), (casing, face.casing)):
        nd = np.array([int(lab.split()[1]) for lab in part.labels])
        assert np.all(np.diff(part.omega) >= 0) and part.omega.min() > 1.0
        if basis == "craig-bampton" and modes.name == "disk":
            assert part.n_modes == 2 * n  # one constraint mode per tip dof
        elif basis == "craig-bampton":
            assert part.omega.max() <= 2e4
        else:
            assert part.omega.max() <= top
        if basis == "family" and modes.name == "disk":
            assert set(nd) == {case.model.nodal_diameter}
        if basis == "family" and modes.name == "casing":
            # harmonics k, N - k, N + k, ... folded on the casing's 40 sectors: 4, 18, 14, 0
            expected = family_diameters(case.model.nodal_diameter, n, case.fem.casing_sectors,
                                        case.fem.casing_sectors)
            assert set(expected) == {0, 4, 14, 18}
            assert case.model.nodal_diameter in nd and set(nd) <= set(expected)
    # the pair's coordinates of the basis (rows of to_pair): the retained pairs are
    # eigenmodes, so every eigenmode set below its cap holds them exactly (unit norm); the
    # disk's Craig-Bampton span holds its pair only approximately (a Ritz space)
    rows = np.linalg.norm(face.to_pair, axis=1)
    np.testing.assert_allclose(rows[:2], 1.0, atol=1e-6)
    if basis == "craig-bampton":
        assert np.all((rows[2:] > 0.99) & (rows[2:] < 1 + 1e-9))
    else:
        np.testing.assert_allclose(rows[2:], 1.0, atol=1e-6)


@pytest.mark.parametrize("disk, key", [
    ({"platform_width": 0.005}, "disk.platform_width"),
    # shanks spread wide over a low hub: clear of the legs under the platform, not at the
    # legs' foot (gmsh aborted the process on this one before the check)
    ({"hub_radius": 0.09, "link_radius": 0.1018, "shank_spacing": 0.0446},
     "disk.shank_spacing")])
def test_linked_parts_that_do_not_fit_name_their_key(disk, key, tmp_path):
    from modalrub.errors import CaseError

    case = load_case(CASE)
    case = case.replace(path=tmp_path / "case.toml",
                        disk=dataclasses.replace(case.disk, **disk))
    with pytest.raises(CaseError) as info:
        mesh_stage.build(case)
    assert info.value.key == key
    assert not mesh_stage.outputs(case)[0].exists()
