"""The modes stage with the beam model, and the paper cases' critical speeds."""

import json
from pathlib import Path

import numpy as np
import pytest

from modalrub.errors import CaseError
from modalrub.loading import load_case, parse_case
from modalrub.stages import modes
from modalrub.stages._modes_beam import compute
from rom import read_modes

CASES = Path(__file__).resolve().parents[2] / "cases"
# Legrand et al. 2009 (docs/model.md 2): the paper's analytical critical speeds, rad/s
PAPER_OMEGA_CT = {3: 301.56, 4: 343.58, 5: 390.37}


def _case(tmp_path, text=""):
    path = tmp_path / "case.toml"
    path.write_text(text)
    return parse_case(text, path)


def test_compute_returns_valid_modes_for_the_default_case(tmp_path):
    case = _case(tmp_path)
    disk, casing = compute(case)
    n, k = case.disk.n_blades, case.model.nodal_diameter
    np.testing.assert_array_equal(disk.ks, np.arange(n // 2 + 1))
    np.testing.assert_array_equal(casing.ks, np.arange(2, case.model.casing_max_k + 1))
    assert (disk.k, casing.k) == (k, k)
    assert disk.interpolation == "points" and casing.interpolation == "hermite"
    assert disk.ndof == n * case.beam.blade_nodes * 3
    assert casing.ndof == case.beam.casing_elements * 4
    np.testing.assert_allclose(disk.angles, 2 * np.pi * np.arange(n) / n)
    assert disk.radius == case.disk.tip_radius and casing.radius == case.casing.radius
    assert disk.damping == case.disk.damping and casing.damping == case.casing.damping
    for s in (disk, casing):
        phi = s.pair
        np.testing.assert_allclose(phi.T @ (s.mass @ phi), np.eye(2), atol=1e-10)
        np.testing.assert_allclose(phi.T @ (s.stiffness @ phi), np.diag(s.omega**2),
                                   rtol=1e-9, atol=1e-9 * s.omega.max() ** 2)
        # docs/model.md 3.3 orientation of the exported pair
        r = s.radial_op @ phi
        amp = np.abs(r).max()
        np.testing.assert_allclose(r, amp * np.stack([np.cos(k * s.angles),
                                                      np.sin(k * s.angles)], axis=1),
                                   atol=1e-9 * amp)
        assert s.pair_displacement.shape == (s.points.shape[0], 2, 2)
        assert s.cells.max() < s.points.shape[0]
    # plot data: the pair's x/y displacement at the plot points agrees with the interface
    # operators where the points coincide (blade tips, ring nodes)
    tips = (np.arange(n) + 1) * case.beam.blade_nodes - 1
    th = disk.angles
    radial_from_plot = (disk.pair_displacement[tips, 0] * np.cos(th)[:, None]
                        + disk.pair_displacement[tips, 1] * np.sin(th)[:, None])
    np.testing.assert_allclose(radial_from_plot, disk.radial_op @ disk.pair, atol=1e-14)
    nodes = np.arange(case.beam.casing_elements) * 4  # 4 plot points per element
    th = casing.angles
    radial_from_plot = (casing.pair_displacement[nodes, 0] * np.cos(th)[:, None]
                        + casing.pair_displacement[nodes, 1] * np.sin(th)[:, None])
    np.testing.assert_allclose(radial_from_plot, casing.radial_op @ casing.pair, atol=1e-14)


def test_modes_stage_writes_files_and_summary(tmp_path):
    case = _case(tmp_path, '[model]\nnodal_diameter = 3\n')
    summary = modes.run(case)
    json.dumps(summary)
    disk = read_modes(case.out / "modes" / "disk.npz")
    casing = read_modes(case.out / "modes" / "casing.npz")
    assert summary["model"] == "beam"
    assert set(summary["frequencies"]["disk"]) >= {str(k) for k in range(1, 11)}
    assert set(summary["frequencies"]["casing"]) == {str(k) for k in range(2, 11)}
    assert summary["omega_bd"] == disk.frequency(3) == pytest.approx(disk.omega[0])
    assert summary["omega_c"] == casing.frequency(3)
    assert summary["critical_speed_analytic"] == pytest.approx(
        (summary["omega_c"] + summary["omega_bd"]) / 3, rel=1e-14)
    # the files hold the matrices the full-order reference needs
    fresh, _ = compute(case)
    assert abs(disk.stiffness - fresh.stiffness).max() == 0
    assert abs(casing.mass - compute(case)[1].mass).max() == 0


@pytest.mark.parametrize("name", ["paper-n22-k3", "paper-n22-k4", "paper-n22-k5"])
def test_paper_cases_reproduce_the_paper_critical_speeds(name):
    case = load_case(CASES / name)
    disk, casing = compute(case)
    k = case.model.nodal_diameter
    omega_ct = (disk.frequency(k) + casing.frequency(k)) / k  # docs/model.md 1
    # the calibration target: within 1% of the paper's value (docs/calibration.md: 0.02%)
    assert omega_ct == pytest.approx(PAPER_OMEGA_CT[k], rel=1e-2)
    assert omega_ct == pytest.approx(PAPER_OMEGA_CT[k], rel=5e-4)


@pytest.mark.parametrize("name", ["paper-n22-k2", "paper-n24-k3"])
def test_other_paper_cases_run(name):
    case = load_case(CASES / name)
    disk, casing = compute(case)
    assert disk.k == casing.k == case.model.nodal_diameter
    assert disk.angles.size == case.disk.n_blades


def test_disk_frequencies_rise_gently_with_the_nodal_diameter(tmp_path):
    # a flexible bladed disk: the lowest family rises with k and levels off towards the
    # blade-dominated frequency (no family crossing, no drop)
    disk, _ = compute(_case(tmp_path))
    f = disk.frequencies
    assert np.all(np.diff(f) > 0)
    assert np.all(np.diff(f, 2)[2:] < 0)  # concave beyond k = 2
    assert f[-1] / f[-2] - 1 < 5e-3


def test_too_many_casing_diameters_for_the_mesh_is_a_case_error(tmp_path):
    case = _case(tmp_path, '[model]\ncasing_max_k = 12\n[beam]\ncasing_elements = 20\n')
    with pytest.raises(CaseError, match="casing_max_k"):
        compute(case)


def test_the_rom_orientation_leaves_the_exported_pairs_as_they_are(tmp_path):
    # rom.build.orient_pair re-checks docs/model.md 3.3 independently (least-squares cos/sin fit,
    # polar factor): on our pairs its turn must be the identity
    from rom.build import orient_pair, reduced_interface

    disk, casing = compute(_case(tmp_path, '[model]\nnodal_diameter = 5\n'))
    for s in (disk, casing):
        pair, check = orient_pair(s)
        assert check["oriented_by"] == "radial"
        assert check["fit_residual"] < 1e-10
        np.testing.assert_allclose(pair, s.pair, atol=1e-9 * np.abs(s.pair).max())
    rom = reduced_interface(disk, casing)
    assert rom.k == 5


@pytest.mark.parametrize("k", [3, 4])
def test_a_disk_with_a_mechanism_at_k_is_refused_by_the_modes_stage(tmp_path, k):
    # blades pinned to the shaft (radial spring only): each blade swings about its root, a
    # zero eigenvalue that comes out as 0 rad/s (k = 3) or as round-off, 1e-2 rad/s (k = 4),
    # beside the casing's hundreds; before, modes passed it and rom failed with an internal
    # error (a pair that cannot be normalised)
    case = _case(tmp_path, f"[model]\nnodal_diameter = {k}\n[beam]\n"
                 "root_tangential_stiffness = 1e-30\nroot_rotational_stiffness = 1e-30\n")
    with pytest.raises(CaseError, match=rf"disk: the k = {k} pair's frequency is .* rad/s, a "
                                        r"mechanism beside the casing's \d+\.\d rad/s"):
        modes.run(case)
    assert not (case.out / "modes").exists()
    # the nominal springs: the same check passes (the pair is 0.98 (k = 3) and 0.57 (k = 4)
    # of the casing's)
    summary = modes.run(_case(tmp_path, f"[model]\nnodal_diameter = {k}\n"))
    assert 0.1 < summary["omega_bd"] / summary["omega_c"] < 10
