"""Checks shared by the 2D-model tests."""

import numpy as np

from fem import cyclic_modes, full_annulus_modes


def assert_sector_matches_full_annulus(sector, material, ks, clamp, k=4) -> None:
    """The cyclic sector solve and the full-annulus solve of the same mesh: every k's two
    frequencies within 1e-6 (only the eigensolver's tolerance separates them) and the
    retained pairs spanning the same space."""
    cyc = cyclic_modes(sector, material=material, ks=ks, k=k, clamp=clamp)
    full = full_annulus_modes(sector, material=material, ks=ks, k=k, clamp=clamp)
    np.testing.assert_array_equal(cyc.ks, full.ks)
    np.testing.assert_allclose(cyc.omega, full.omega, rtol=1e-6)
    overlap = full.pair.T @ (cyc.mass @ cyc.pair)
    np.testing.assert_allclose(np.linalg.svd(overlap, compute_uv=False), 1.0, atol=1e-5)
