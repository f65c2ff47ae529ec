"""The modal interface: orientation, sampling, file format, full-order basis."""

import numpy as np
import pytest

from rom import (
    INTERFACE_FORMAT_VERSION,
    ModalInterface,
    full_interface,
    interface_rows,
    read_interface,
    reduced_interface,
    spectral_slopes,
    write_interface,
)
from tests.rom.synthetic import casing_modes, disk_modes

K = 4


@pytest.fixture(scope="module")
def face():
    return reduced_interface(disk_modes(k=K), casing_modes(k=K))


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_orientation_cos_sin(sign):
    # docs/model.md 3.3: mode 1 radial ~ cos(k theta), mode 2 ~ sin(k theta), both structures
    face = reduced_interface(disk_modes(k=K, turn=1.1), casing_modes(k=K, turn=-2.0,
                                                                    sign=sign))
    for s, alpha in ((face.casing, 0.47), (face.disk, 0.25)):
        th = s.angles
        np.testing.assert_allclose(s.radial[:, 0], alpha * np.cos(K * th), atol=1e-12)
        np.testing.assert_allclose(s.radial[:, 1], alpha * np.sin(K * th), atol=1e-12)
    # inextensional ring (u' + v = 0): u = -sin(k theta)/k for v = cos(k theta)
    th = face.casing.angles
    np.testing.assert_allclose(face.casing.tangential[:, 0], -0.47 * np.sin(K * th) / K,
                               atol=1e-12)
    # the disk's tangential pattern follows its radial one (lean 0.5 in the synthetic disk)
    np.testing.assert_allclose(face.disk.tangential, 0.5 * face.disk.radial, atol=1e-12)


def test_mode_two_is_mode_one_turned(face):
    # mode 2 is mode 1 turned by pi/(2k): its radial pattern at theta equals mode 1's at
    # theta - pi/(2k) (evaluated through the Hermite interpolant between casing nodes)
    c = face.casing
    n = c.n_points
    shift = np.pi / (2 * K)
    x = ((c.angles - shift) / (2 * np.pi) % 1.0) * n
    e = np.floor(x).astype(int) % n
    s = x - np.floor(x)
    e1 = (e + 1) % n
    hw = [1 - 3 * s**2 + 2 * s**3, s - 2 * s**2 + s**3, 3 * s**2 - 2 * s**3, -s**2 + s**3]
    turned = (hw[0] * c.radial[e, 0] + hw[1] * c.radial_slope[e, 0] + hw[2] * c.radial[e1, 0]
              + hw[3] * c.radial_slope[e1, 0])
    # Hermite interpolation error of a k = 4 cosine on 40 elements: O((2 pi/40)^4) ~ 1e-3
    np.testing.assert_allclose(turned, c.radial[:, 1], atol=2e-3 * 0.47)


def test_flexibility_contains_the_pair(face):
    # M^-1 = sum over all modes phi phi^T >= the retained modes' part S S^T
    for s in (face.casing, face.disk):
        assert s.flexibility is not None
        assert s.residual_flexibility_min() > -1e-10
        np.testing.assert_allclose(s.gram, np.eye(2), atol=1e-12)


def test_round_trip(tmp_path, face):
    path = tmp_path / "rom.npz"
    write_interface(path, face)
    back = read_interface(path)
    assert isinstance(back, ModalInterface) and back.k == K and back.model == "beam"
    for name in ("casing", "disk"):
        a, b = getattr(face, name), getattr(back, name)
        for arr in ("omega", "damping", "angles", "radial", "tangential", "flexibility"):
            np.testing.assert_array_equal(getattr(a, arr), getattr(b, arr))
    assert back.info["casing.oriented_by"] == "radial"


def test_read_rejects_bad_files(tmp_path, face):
    path = tmp_path / "rom.npz"
    write_interface(path, face)
    data = dict(np.load(path))
    broken = tmp_path / "broken.npz"
    broken.write_bytes(path.read_bytes()[:200])
    with pytest.raises(ValueError, match="broken.npz"):
        read_interface(broken)
    data["format_version"] = np.array(99)
    np.savez(tmp_path / "v99.npz", **data)
    with pytest.raises(ValueError, match="format_version 99"):
        read_interface(tmp_path / "v99.npz")
    data["format_version"] = np.array(INTERFACE_FORMAT_VERSION)
    data["disk.gram"] = np.array([[1.0, 0.01], [0.01, 1.0]])
    np.savez(tmp_path / "gram.npz", **data)
    with pytest.raises(ValueError, match="mass-orthonormal"):
        read_interface(tmp_path / "gram.npz")
    data["disk.gram"] = np.eye(2)
    data["casing.radial"] = data["casing.radial"][:-1]
    np.savez(tmp_path / "shape.npz", **data)
    with pytest.raises(ValueError, match="radial must be"):
        read_interface(tmp_path / "shape.npz")
    data["casing.radial"] = np.full_like(data["casing.tangential"], np.nan)
    np.savez(tmp_path / "nan.npz", **data)
    with pytest.raises(ValueError, match="non-finite"):
        read_interface(tmp_path / "nan.npz")


def test_not_a_pair_is_refused():
    modes = casing_modes(k=K)
    pair = modes.pair.copy()
    pair[: modes.angles.size, 1] += 0.3 * np.cos(3 * modes.angles)  # a k = 3 component
    from dataclasses import replace
    with pytest.raises(ValueError, match="not a k = 4 harmonic"):
        reduced_interface(disk_modes(k=K), replace(modes, pair=pair))


def test_spectral_slopes_hermite_order_four():
    # The Hermite rule with the trigonometric interpolant's slopes reproduces cos(k theta)
    # between the points with an error O((2 pi / n)^4) (cubic Hermite interpolation).
    errors, sizes = [], np.array([32, 64, 128])
    for n in sizes:
        th = 2 * np.pi * np.arange(n) / n
        v = np.cos(K * th)
        slope = spectral_slopes(n) @ v
        np.testing.assert_allclose(slope, -K * np.sin(K * th) * 2 * np.pi / n, atol=1e-12)
        s = 0.5
        mid = (1 - 3 * s**2 + 2 * s**3) * v + (s - 2 * s**2 + s**3) * slope \
            + (3 * s**2 - 2 * s**3) * np.roll(v, -1) + (-s**2 + s**3) * np.roll(slope, -1)
        errors.append(np.abs(mid - np.cos(K * (th + np.pi / n))).max())
    order = -np.polyfit(np.log(sizes), np.log(errors), 1)[0]
    assert abs(order - 4) < 0.2


def test_full_interface_contains_the_pair():
    disk, casing = disk_modes(k=K), casing_modes(k=K)
    face = full_interface(disk, casing)
    assert face.casing.n_modes == casing.ndof and face.disk.n_modes == disk.ndof
    # the synthetic stiffness has the pair at omega_k and the rest at 20 omega_k
    np.testing.assert_allclose(np.sort(face.casing.omega)[:2], casing.omega, rtol=1e-8)
    np.testing.assert_allclose(face.casing.omega.max(), 20 * casing.omega[0], rtol=1e-8)
    # q_pair = to_pair q: the pulse (generalised force of a unit force on q_c1) maps to
    # (1, 0) of the casing pair, since P^T M Phi Phi^T M P = I
    np.testing.assert_allclose(face.to_pair @ face.pulse, [1, 0, 0, 0], atol=1e-10)
    # all modes kept: the basis's own flexibility, S Phi Phi^T S^T, is the structure's
    # S M^-1 S^T (Phi Phi^T = M^-1 for a complete M-orthonormal basis), here by a dense inverse
    for s, modes in ((face.casing, casing), (face.disk, disk)):
        assert s.flexibility is None  # the multipliers are the basis's own
        rows = interface_rows(modes).toarray()
        if modes.name == "casing":  # sampling() order: radial, slope, tangential, slope
            n = modes.angles.size
            rows = rows[np.r_[0:n, 2 * n:3 * n, n:2 * n, 3 * n:4 * n]]
        direct = rows @ np.linalg.inv(modes.mass.toarray()) @ rows.T
        sampled = s.sampling()
        np.testing.assert_allclose(sampled @ sampled.T, direct,
                                   atol=1e-9 * np.abs(direct).max())


def test_truncated_basis_keeps_the_low_modes():
    disk, casing = disk_modes(k=K), casing_modes(k=K)
    # the synthetic stiffness: the pair at omega_k, every other mode at 20 omega_k
    cut = 5 * max(disk.omega[0], casing.omega[0])
    face = full_interface(disk, casing, max_frequency=cut)
    assert face.casing.n_modes == 2 and face.disk.n_modes == 2
    assert face.basis == "cutoff"
    np.testing.assert_allclose(face.to_pair @ face.pulse, [1, 0, 0, 0], atol=1e-10)
