"""The run plan (contact.plan): one derivation of the step, the duration and the pulse."""

import dataclasses
import math

import numpy as np
import pytest

from contact.plan import StepTooLarge, base_steps, plan_run, stability_limit
from modalrub.cli import main
from modalrub.loading import parse_case
from modalrub.stages import _modes_beam, simulate
from rom import build_interface


@pytest.fixture(scope="module")
def beam_modes():
    return _modes_beam.compute(parse_case("", "case.toml"))


@pytest.mark.parametrize("basis, method", [("craig-bampton", "lagrange"), ("pair", "lcp"),
                                           ("craig-bampton", "penalty")])
def test_plan_derives_the_step_duration_and_pulse(beam_modes, basis, method):
    # the derivations written out (docs/contact.md 1): h = min(safety 2 / omega_max,
    # T_pass / steps_per_passage), T_pass = 2 pi / (N Omega); 200 revolutions; outputs every
    # round(1 / (rate h)) steps; the pulse's F from alpha_c 2 (F / w_c^2) |sin(w_c tau / 2)|
    # = reach g0 (the free casing's response to a rectangular pulse), over round(tau / h) steps;
    # the plan lasts max_extension (2) times the 200 revolutions, judged first at 200
    face = build_interface(*beam_modes, basis=basis)
    case = parse_case(f'[rom]\nbasis = "{basis}"\n[contact]\nmethod = "{method}"\n')
    settings = simulate.settings(case)
    speed = 343.0
    plan = plan_run(face, settings, speed)
    limit = stability_limit(face, method=method, penalty_stiffness=1e8)
    if method != "penalty":
        assert limit == pytest.approx(2 / face.omega_max, rel=1e-14)
    h = min(0.5 * limit, 2 * math.pi / (22 * speed) / 100)
    assert plan.step == pytest.approx(h, rel=1e-14)
    assert plan.duration == pytest.approx(2 * 200 * 2 * math.pi / speed, rel=1e-14)
    assert base_steps(plan, settings) == math.ceil(200 * 2 * math.pi / speed / plan.step
                                                   - 1e-9)
    assert plan.n_steps == math.ceil(plan.duration / plan.step - 1e-9)
    assert plan.output_every == max(1, round(1 / (20000.0 * plan.step)))
    assert plan.pulse_steps == round(1e-4 / plan.step) and plan.pulse_scale == 1.0
    w, alpha = face.pair_omega[0], face.pair_alpha[0]
    reach = alpha * 2 * plan.pulse_amplitude / w**2 * abs(np.sin(w * 1e-4 / 2))
    assert reach == pytest.approx(2 * 0.01, rel=1e-12)
    # the lagrange law's variant is the plan's: the paper's physical correction where the
    # interface holds the blocks of M^-1 (the pair), the basis's own multipliers otherwise
    assert plan.correction == ({"pair": "physical"}.get(basis, "modal")
                               if method == "lagrange" else None)


def test_a_pulse_shorter_than_half_a_step_keeps_its_impulse(beam_modes):
    face = build_interface(*beam_modes, basis="pair")
    settings = dataclasses.replace(simulate.settings(parse_case("")), pulse_duration=1e-6)
    plan = plan_run(face, settings, 343.0)
    # one step of force 2 F tau / h: the impulse F tau of the pulse (contact.plan.make_plan)
    assert plan.pulse_steps == 1
    assert plan.pulse_scale == pytest.approx(2 * 1e-6 / plan.step)


def test_a_given_step_above_the_limit_is_bad_input(beam_modes, tmp_path, capsys):
    face = build_interface(*beam_modes, basis="craig-bampton")
    limit = 2 / face.omega_max
    settings = dataclasses.replace(simulate.settings(parse_case("")), step=1.5 * limit)
    with pytest.raises(StepTooLarge, match="stability limit"):
        plan_run(face, settings, 343.0)
    # through the command line: one line naming the key, exit 2 (bad input), nothing run
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "case.toml").write_text(
        f"[time]\nstep = {1.5 * limit!r}\nrevolutions = 1.0\n[study]\nspeeds = [343.0]\n")
    assert main(["run", str(tmp_path / "c"), "--until", "simulate"]) == 2
    err = capsys.readouterr().err
    assert "time.step" in err and "stability limit" in err
    assert not (tmp_path / "c" / "out" / "sim" / "sweep.npz").exists()
