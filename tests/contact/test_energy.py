"""The run's modal energy by structure, nodal diameter and family (contact.energy)."""

import dataclasses

import numpy as np
import pytest

from contact.energy import (
    Diameters,
    by_diameter,
    energy_pattern,
    mode_groups,
    tail_energy,
)
from contact.integrator import Integration, simulate
from contact.plan import make_plan
from rom import reduced_interface
from tests.rom.synthetic import casing_modes, disk_modes


def _labelled(casing_labels, casing_omega, disk_labels, disk_omega):
    face = reduced_interface(disk_modes(), casing_modes())
    c, d = face.casing, face.disk

    def grown(s, labels, omega):  # the structure with len(labels) modes, fields repeated
        m = len(labels)
        cols = {name: np.resize(getattr(s, name), (getattr(s, name).shape[0], m))
                for name in ("radial", "tangential", "radial_slope", "tangential_slope")
                if getattr(s, name) is not None}
        return dataclasses.replace(s, omega=np.asarray(omega, float),
                                   damping=np.full(m, s.damping[0]), labels=tuple(labels),
                                   gram=None, flexibility=None, stress=None, **cols)

    return dataclasses.replace(face, casing=grown(c, casing_labels, casing_omega),
                               disk=grown(d, disk_labels, disk_omega),
                               to_pair=np.zeros((4, len(casing_labels) + len(disk_labels))),
                               pulse=np.zeros(len(casing_labels) + len(disk_labels)))


def test_groups_from_the_labels():
    # diameters from the basis's labels ("nd p", "h p", the pair's k); families numbered by
    # frequency within a diameter, a cos/sin pair of one frequency one family
    face = _labelled(["nd 2", "nd 2", "nd 2", "nd 2", "nd 0", "h 3"],
                     [30.0, 30.0 * (1 + 1e-9), 900.0, 900.0, 50.0, 70.0],
                     ["pair cos", "pair sin"], [500.0, 500.0])
    g = mode_groups(face)
    assert g.part.tolist() == [0, 0, 0, 0, 0, 0, 1, 1]
    assert g.nd.tolist() == [2, 2, 2, 2, 0, 3, face.k, face.k]
    assert g.family.tolist() == [1, 1, 2, 2, 1, 1, 1, 1]
    with pytest.raises(ValueError, match="mode label 'x 1'"):
        mode_groups(_labelled(["x 1"], [1.0], ["nd 1"], [1.0]))


def test_a_synthetic_response_is_split_into_its_modes():
    # energies put on known modes come back on their groups exactly, and the shares are
    # those groups' parts of the total
    face = _labelled(["nd 2", "nd 2", "nd 4", "nd 4", "nd 4", "nd 4"],
                     [30.0, 30.0, 200.0, 200.0, 800.0, 800.0],
                     ["nd 4", "nd 4", "nd 6"], [400.0, 400.0, 600.0])
    g = mode_groups(face)
    per_mode = np.array([3.0, 1.0, 0.5, 0.5, 0.25, 0.0, 2.0, 1.0, 1.75])
    blocks = np.vstack([per_mode * 100.0, per_mode, per_mode])  # a pulse, then the tail
    time = np.linspace(0.0, 1.0, 101)
    d = tail_energy(np.array([0.0, 0.7, 0.85]), blocks, time, g)
    np.testing.assert_array_equal(d.by_nd[0], [0, 0, 4.0, 0, 1.25, 0, 0])
    np.testing.assert_array_equal(d.by_nd[1], [0, 0, 0, 0, 3.0, 0, 1.75])
    assert d.by_family == {(0, 2, 1): 4.0, (0, 4, 1): 1.0, (0, 4, 2): 0.25, (1, 4, 1): 3.0,
                           (1, 6, 1): 1.75}
    assert d.total == per_mode.sum() == sum(d.by_family.values())
    assert energy_pattern(d) == "casing ND 2 (40%), disk ND 4 (30%), disk ND 6 (18%)"
    assert energy_pattern(d, families=True, top=5) == (
        "casing ND 2 family 1 (40%), disk ND 4 family 1 (30%), disk ND 6 family 1 (18%), "
        "casing ND 4 family 1 (10%)")  # family 2's 2.5% is under the 5% floor
    shares = by_diameter(per_mode, g) / per_mode.sum()
    assert shares.sum() == pytest.approx(1.0, abs=1e-15)
    assert energy_pattern(Diameters(np.zeros((2, 3)), {})) == ""


def _beam_face():
    from modalrub.loading import parse_case
    from modalrub.stages._modes_beam import compute
    from rom import build_interface
    disk, casing = compute(parse_case("", "case.toml"))
    return build_interface(disk, casing, basis="craig-bampton")


def test_blocks_are_the_mean_of_the_sampled_mode_energies():
    # the kernel's running block sums are the mean, over each revolution's sampled outputs
    # (every stress_every-th of the run), of the modes' energies E_{n-1/2} that the energy
    # audit records at the outputs; a run cut into stretches gives the same blocks
    from contact.integrator import STRESS_RATE
    face = _beam_face()
    speed = 335.0
    plan = make_plan(face, speed=speed, clearance=0.01, friction=0.1, method="lagrange",
                     step=2e-6, duration=3.5 * 2 * np.pi / speed, output_rate=2e4,
                     pulse_amplitude=0.0, pulse_duration=1e-4, divergence_amplitude=0.05,
                     mode_energy=True,
                     initial_velocity=np.where(np.arange(face.n_modes) < 8, 0.5, 0.0))
    whole = simulate(face, plan)
    every = max(1, round(1.0 / (plan.output_every * plan.step * STRESS_RATE)))
    per_block = round(2 * np.pi / speed / (plan.output_every * plan.step))
    index = np.arange(whole.time.size)
    index[-1] = (plan.n_steps + plan.output_every - 1) // plan.output_every
    sampled = index % every == 0
    assert whole.block_energy.shape == (4, face.n_modes)
    for b in range(4):
        inside = sampled & (index // per_block == b)
        np.testing.assert_allclose(whole.block_energy[b],
                                   whole.mode_energy[inside].mean(axis=0), rtol=1e-12,
                                   atol=1e-12 * whole.mode_energy.max())
        assert whole.block_time[b] == pytest.approx(b * per_block * plan.output_every *
                                                    plan.step)
    parts = Integration(face, plan)
    for last in (777, 4321, 9999, plan.n_steps):
        parts.advance(last)
    cut = parts.run()
    np.testing.assert_array_equal(cut.block_energy, whole.block_energy)


def test_a_partial_block_counts_by_its_samples():
    # the tail's mean weights each block by the samples it holds: a run's last block, cut
    # short, does not count as a whole revolution
    face = _labelled(["nd 2"], [30.0], ["nd 4"], [400.0])
    g = mode_groups(face)
    blocks = np.array([[1.0, 1.0], [3.0, 1.0], [100.0, 1.0]])
    time = np.linspace(0.0, 1.0, 11)
    d = tail_energy(np.array([0.7, 0.8, 0.9]), blocks, time, g, np.array([90, 90, 2]))
    assert d.by_nd[0, 2] == pytest.approx((90 * 1.0 + 90 * 3.0 + 2 * 100.0) / 182)
    assert d.by_nd[1, 4] == pytest.approx(1.0)


def test_tables_of_other_widths_join_a_sweep():
    # rows whose models carry different top diameters (a checked sweep: the basis's and the
    # full order's) are padded with zeros, not NaN; a row without a table stays unknown
    from contact.energy import zone_leaders
    from contact.results import _energy_table
    table = _energy_table([((1.0, 2.0), (3.0, 4.0)), ((1.0, 2.0, 5.0), (0.0, 1.0, 2.0)), None])
    assert table.shape == (3, 2, 3)
    np.testing.assert_array_equal(table[0], [[1.0, 2.0, 0.0], [3.0, 4.0, 0.0]])
    assert np.isnan(table[2]).all()
    zones = zone_leaders(["sustained", "sustained", "damped"], list(table))
    assert [z for z, _ in zones] == [[0, 1]]
    # the leaders: the mean shares over the zone's speeds (the disk's ND 1: 4/10 and 1/11)
    lead = zones[0][1]
    assert [(p, n) for p, n, _ in lead] == [("disk", 1), ("casing", 2), ("casing", 1)]
    assert [v for _, _, v in lead] == pytest.approx(
        [(0.4 + 1 / 11) / 2, (0.0 + 5 / 11) / 2, (0.2 + 2 / 11) / 2])
