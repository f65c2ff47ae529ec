"""The reduced bases (rom.bases) on the paper's beam model: invariants and the family rule."""

import math

import numpy as np
import pytest
import scipy.linalg as sla

from contact.plan import gap_gradients
from modalrub.loading import parse_case
from modalrub.stages._modes_beam import compute
from rom import build_interface, interface_rows, structure_basis
from rom.bases import family_diameters, fold


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    """(disk, casing) modes of the default case (N = 22, k = 4)."""
    path = tmp_path_factory.mktemp("case") / "case.toml"
    return compute(parse_case("", path))


def _static_flexibility(basis):
    """S Phi diag(1 / omega^2) Phi^T S^T of a basis, for its structure's interface rows."""
    return lambda s: (s @ basis.vectors / basis.omega**2) @ (s @ basis.vectors).T


@pytest.mark.parametrize("kind, cut", [("craig-bampton", 0.0), ("craig-bampton", 1e4),
                                        ("family", 1e4), ("cutoff", 1e4)])
def test_every_basis_is_mass_orthonormal_and_modal(paper, kind, cut):
    for modes in paper:
        b = structure_basis(modes, kind, max_frequency=cut, fixed_interface_frequency=cut)
        phi = b.vectors
        np.testing.assert_allclose(phi.T @ (modes.mass @ phi), np.eye(b.omega.size),
                                   atol=1e-9)
        stiff = phi.T @ (modes.stiffness @ phi)
        np.testing.assert_allclose(stiff, np.diag(b.omega**2),
                                   atol=1e-9 * b.omega.max() ** 2)
        assert len(b.labels) == b.omega.size and np.all(np.diff(b.omega) >= 0)


def test_craig_bampton_reproduces_the_static_tip_flexibility(paper):
    # the constraint modes K^-1 S^T lie in the basis, so its static flexibility at the blade
    # tips is the full model's S K^-1 S^T (a direct dense solve here) to round-off, with a
    # handful of modes; a truncated eigenbasis of about the same size is far off
    disk, _ = paper
    s = interface_rows(disk).toarray()
    exact = s @ sla.solve(disk.stiffness.toarray(), s.T, assume_a="sym")
    cb = structure_basis(disk, "craig-bampton")
    assert cb.omega.size == s.shape[0] == 2 * disk.angles.size  # constraint modes only
    err = np.abs(_static_flexibility(cb)(s) - exact).max() / np.abs(exact).max()
    assert err < 1e-8, err
    cut = structure_basis(disk, "cutoff", max_frequency=float(cb.omega.max()))
    err_cut = np.abs(_static_flexibility(cut)(s) - exact).max() / np.abs(exact).max()
    assert err_cut > 1e-3, err_cut
    # adding fixed-interface modes keeps it exact
    richer = structure_basis(disk, "craig-bampton", fixed_interface_frequency=1e4)
    assert richer.omega.size > cb.omega.size
    err = np.abs(_static_flexibility(richer)(s) - exact).max() / np.abs(exact).max()
    assert err < 1e-8, err


def test_craig_bampton_keeps_the_whole_ring(paper):
    # the beam ring's contact line (values and slopes at every node) is every dof: the
    # basis is the whole flexible ring (the three rigid-body motions excluded)
    _, casing = paper
    cb = structure_basis(casing, "craig-bampton")
    assert cb.omega.size == casing.ndof - 3


def test_cutoff_every_mode_is_the_full_order_reference(paper):
    full = build_interface(*paper, basis="cutoff", max_frequency=math.inf)
    assert full.n_modes == sum(m.ndof for m in paper) - 3
    # complete M-orthonormal basis of the held system: Phi Phi^T = M^-1 on the disk
    disk = paper[0]
    s = full.disk.sampling()
    rows = interface_rows(disk).toarray()
    direct = rows @ np.linalg.solve(disk.mass.toarray(), rows.T)
    np.testing.assert_allclose(s @ s.T, direct, atol=1e-9 * np.abs(direct).max())


def _nodal_diameters(modes, vectors):
    """Nodal diameter of each vector from the DFT over its sectors (sector-major dof)."""
    n = modes.sectors
    z = vectors.reshape(n, modes.ndof // n, -1)
    power = (np.abs(np.fft.rfft(z, axis=0)) ** 2).sum(axis=1)
    return np.argmax(power, axis=0), power.max(axis=0) / power.sum(axis=0)


def test_family_rule_against_the_full_annulus_decomposition(paper):
    # every casing mode of the full ring, by its nodal diameter p (from the sector DFT: each
    # is a pure harmonic); its coupling to the disk's k-family is the k-pattern content of its
    # radial field sampled at the N rotating blade tips, over several rotor positions. The
    # rule (rom.bases): coupled exactly when p = fold_n(h) for some h = |+-k + r N|
    disk, casing = paper
    k, n_blades, n = disk.k, disk.angles.size, casing.sectors
    face = build_interface(disk, casing, basis="cutoff")
    nd, purity = _nodal_diameters(casing, structure_basis(casing, "cutoff").vectors)
    assert purity.min() > 1 - 1e-9
    coupling = np.zeros(nd.size)
    for offset in np.linspace(0.0, 2 * np.pi / n_blades, 5, endpoint=False):
        g = gap_gradients(face, offset)[:, :face.casing.n_modes]
        theta = disk.angles + offset
        for w in (np.cos(k * theta), np.sin(k * theta)):
            coupling = np.maximum(coupling, np.abs(w @ g))
    coupled = {int(p) for p in np.unique(nd[coupling > 1e-8 * coupling.max()])}
    assert coupled == set(family_diameters(k, n_blades, n, max_harmonic=20 * n))
    # the first aliasing already holds k, N - k, N + k and 2N - k
    assert set(family_diameters(k, n_blades, n, max_harmonic=n)) == \
        {fold(h, n) for h in (k, n_blades - k, n_blades + k, 2 * n_blades - k)}
    # the disk's family is one nodal diameter, every branch of it
    fam = structure_basis(disk, "family", max_frequency=math.inf)
    nd_disk, purity = _nodal_diameters(disk, fam.vectors)
    assert set(nd_disk) == {k} and purity.min() > 1 - 1e-9
    assert fam.omega.size == 2 * disk.ndof // disk.sectors


def test_cutoff_above_every_mode_runs_as_the_full_order_model(tmp_path):
    # [rom] basis = "cutoff" with a cut-off above the highest mode (1.8e6 rad/s, the beam
    # model's) and model.type = "beam-full" are one model: the same interface, and a rubbing
    # run on each gives the same history to round-off
    from contact.integrator import simulate
    from contact.plan import make_plan
    from modalrub.stages import modes as modes_stage
    from modalrub.stages import rom as rom_stage

    faces = []
    for name, text in (("cut", '[rom]\nbasis = "cutoff"\nmax_frequency = 1e9\n'),
                       ("full", '[model]\ntype = "beam-full"\n')):
        (tmp_path / name).mkdir()
        (tmp_path / name / "case.toml").write_text(text)
        case = parse_case(text, tmp_path / name / "case.toml")
        modes_stage.run(case)
        faces.append(rom_stage.interface(case))
    cut, full = faces
    assert cut.n_modes == full.n_modes == 817
    np.testing.assert_array_equal(cut.disk.radial, full.disk.radial)
    kw = dict(speed=335.0, clearance=0.01, friction=0.1, method="lagrange", step=5e-7,
              duration=4e-3, output_rate=1e5, pulse_amplitude=4e5, pulse_duration=1e-4,
              divergence_amplitude=0.05)
    a, b = simulate(cut, make_plan(cut, **kw)), simulate(full, make_plan(full, **kw))
    assert a.stats["contact_steps"] > 0
    np.testing.assert_allclose(a.q, b.q, rtol=0, atol=1e-12 * np.abs(b.q).max())
