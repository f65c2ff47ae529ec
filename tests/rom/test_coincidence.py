"""Coincidences of the casing's waves with the disk's families (rom.coincidence)."""

import pytest

from rom.coincidence import KINDS, Coincidence, coincidences, in_range
from rom.interface import critical_speed

N = 22


def test_first_order_is_the_critical_speed():
    # h = p = k, the paper's pair: Omega = (wc + wd) / k, rom.interface.critical_speed
    found = coincidences({(4, 1): 876.75}, {(4, 1): 497.77}, N, (0.0, 1000.0))
    assert found == [Coincidence(critical_speed(876.75, 497.77, 4), 4, 1, 4, 1, KINDS[0],
                                 876.75, 497.77)]
    assert found[0].first_order


def test_the_blade_tips_alias_the_casing_diameters():
    # cos(h theta_j) over N tips is nodal diameter fold(h, N): casing h = 18 = N - 4 and
    # h = 26 = N + 4 meet the disk's 4-family, h = 5 does not (docs/contact.md 2.1's rule)
    casing = {(18, 1): 9000.0, (26, 1): 20000.0, (5, 1): 1418.0, (0, 1): 1000.0}
    disk = {(4, 1): 500.0, (4, 2): 1500.0}
    found = coincidences(casing, disk, N, (0.0, 1e4), kinds=KINDS)
    assert {(c.casing_nd, c.disk_nd) for c in found} == {(18, 4), (26, 4)}
    assert not any(c.first_order for c in found)
    by = {(c.casing_nd, c.disk_family, c.kind): c.speed for c in found}
    assert by[(18, 1, KINDS[0])] == pytest.approx(9500.0 / 18)
    assert by[(18, 2, KINDS[1])] == pytest.approx(7500.0 / 18)
    assert by[(26, 1, KINDS[0])] == pytest.approx(20500.0 / 26)
    # (wd - wc)/h needs a disk family above the casing's wave: none here
    assert not [c for c in found if c.kind == KINDS[2]]
    assert [c.speed for c in found] == sorted(c.speed for c in found)


def test_range_families_and_kinds():
    info = {"casing": [[3, 1, 457.2], [3, 2, 30000.0]],
            "disk": [[3, 1, 447.6], [3, 2, 1400.0], [3, 3, 2000.0]]}
    # (457.2 + 447.6) / 3 = 301.6 and (1400 - 457.2) / 3 = 314.3 in 300-320 rad/s (+-5%)
    got = in_range(info, N, [300.0, 310.0, 320.0])
    assert [(round(c.speed, 1), c.kind, c.disk_family) for c in got] == [
        (301.6, KINDS[0], 1), (314.3, KINDS[2], 2)]
    assert in_range(info, N, [300.0, 320.0], kinds=KINDS[:1])[0].disk_family == 1
    assert len(in_range(info, N, [300.0, 320.0], max_family=1)) == 1
    with pytest.raises(ValueError, match="kinds must be among"):
        coincidences({}, {}, N, (0, 1), kinds=("wc/h",))
