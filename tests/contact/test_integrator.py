"""Verification of the contact integrator: rates and invariants (docs/model.md 4)."""

import dataclasses

import numpy as np
import pytest

from contact.integrator import simulate
from contact.plan import StepTooLarge, make_plan, stability_limit
from rom import StructureInterface, reduced_interface
from tests.casefiles import run_settings
from tests.rom.synthetic import casing_modes, disk_modes, interface, one_blade, rigid_casing

G0 = 0.01


def _run(face, **kw):
    args = dict(speed=340.0, clearance=G0, friction=0.3, method="lagrange", step=1e-5,
                duration=0.05, output_rate=1e5, pulse_amplitude=0.0, pulse_duration=1e-4,
                divergence_amplitude=0.05)
    args.update(kw)
    return simulate(face, make_plan(face, **args))


def test_free_damped_oscillator_order_two():
    # no contact (clearance 1 m): each coordinate is q0 exp(-xi w t) (cos(wd t) +
    # xi w / wd sin(wd t)), the damped oscillator released from rest at q0 (closed form)
    face = reduced_interface(disk_modes(), casing_modes())
    omega = np.concatenate([face.casing.omega, face.disk.omega])
    xi = np.concatenate([face.casing.damping, face.disk.damping])
    q0 = np.array([1e-3, -2e-3, 3e-3, 1e-3])
    t_end = 0.02
    steps = np.array([4e-5, 2e-5, 1e-5, 5e-6])
    errors = []
    for h in steps:
        run = _run(face, clearance=1.0, step=h, duration=t_end, output_rate=1 / (50 * h),
                   initial_displacement=q0)
        assert run.stats["contact_steps"] == 0
        t = run.time[:, None]
        wd = omega * np.sqrt(1 - xi**2)
        exact = q0 * np.exp(-xi * omega * t) * (np.cos(wd * t) + xi * omega / wd
                                                 * np.sin(wd * t))
        errors.append(np.abs(run.q - exact).max())
    order = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert abs(order - 2) < 0.1, (order, errors)


def test_step_above_stability_limit_is_refused():
    face = reduced_interface(disk_modes(), casing_modes())
    limit = 2 / face.omega_max  # explicit central differences (docs/model.md 4.2)
    assert stability_limit(face, method="lagrange", penalty_stiffness=1e8) == \
        pytest.approx(limit)
    with pytest.raises(StepTooLarge, match=f"{limit:.4g} s"):
        _run(face, step=1.01 * limit)
    # the penalty law stiffens the system: its limit is shorter
    assert stability_limit(face, method="penalty", penalty_stiffness=1e8) < limit


def test_clockwise_rotation_is_refused():
    # the sliding-friction directions are those of Omega > 0 (docs/model.md 1 and 4.1)
    face = reduced_interface(disk_modes(), casing_modes())
    with pytest.raises(ValueError, match="speed must be >= 0"):
        _run(face, speed=-340.0)


def _residual_forces(run, face, h, method):
    """Generalised contact forces from the discrete equation of motion (every step output):
    r_n = (q_{n+1} - 2 q_n + q_{n-1})/h^2 + D (q_{n+1} - q_{n-1})/2h + K q_n.

    The physical correction ("lagrange", contact.kernel) moves q by h^2 P^T C lambda instead
    of a P^T C lambda, a = 1/(1/h^2 + xi omega/h): its force is r / (1 + xi omega h)."""
    q = run.q
    omega = np.concatenate([face.casing.omega, face.disk.omega])
    xi = np.concatenate([face.casing.damping, face.disk.damping])
    acc = (q[2:] - 2 * q[1:-1] + q[:-2]) / h**2
    vel = (q[2:] - q[:-2]) / (2 * h)
    r = acc + 2 * xi * omega * vel + omega**2 * q[1:-1]
    force = r / (1 + xi * omega * h) if method == "lagrange" else r
    return force, r, vel


@pytest.mark.parametrize("method", ["lagrange", "lcp"])
def test_one_blade_on_rigid_casing(method):
    blade = one_blade()
    face = interface(rigid_casing(), blade)
    h, mu = 1e-5, 0.4
    v0 = np.array([0.0, 0.0, 20.0, 5.0])  # outward tip velocity: it hits the casing
    run = _run(face, method=method, step=h, duration=0.08, output_rate=1 / h, friction=mu,
               initial_velocity=v0)
    lam = run.normal_force[:, 0]
    assert run.stats["contact_steps"] >= 3
    # active gap after correction is zero to round-off, never negative; lambda >= 0
    assert run.gap.min() > -1e-12 * G0
    touching = lam > 0
    assert np.abs(run.gap[touching, 0]).max() < 1e-12 * G0
    assert lam.min() >= 0
    # physical tip forces from the disk's modal residual: r = R^T f_r + T^T f_t
    force, r, vel = _residual_forces(run, face, h, method)
    tip = np.vstack([blade.radial, blade.tangential])  # (2, 2): rows radial, tangential
    f = np.linalg.solve(tip.T, force[:, 2:].T).T  # (n, 2): radial, tangential tip forces
    fr, ft = f[:, 0], f[:, 1]
    # the recorded lambda is the contact force of the step that produced state n+1
    lam_step = lam[2:]
    np.testing.assert_allclose(-fr, lam_step, atol=1e-9 * lam.max())
    # tangential force = mu times the normal one, braking the blade (negative tangential)
    np.testing.assert_allclose(ft, mu * fr, atol=1e-9 * lam.max())
    # energy balance with the scheme's energy at half steps (kinetic from (q_{n+1} - q_n)/h,
    # strain from w^2 q_n q_{n+1}): E - E0 = work of the contact and friction forces, computed
    # from the physical lambda and tip motions, minus the damping loss
    omega, xi = blade.omega, blade.damping
    q = run.q[:, 2:]
    half = (q[1:] - q[:-1]) / h
    energy = 0.5 * (half**2).sum(1) + 0.5 * (omega**2 * q[1:] * q[:-1]).sum(1)
    ub, vb = q @ blade.radial[0], q @ blade.tangential[0]
    scale = 1 + xi * omega * h if method == "lagrange" else np.ones(2)
    dub, dvb = (ub[2:] - ub[:-2]) / 2, (vb[2:] - vb[:-2]) / 2
    # contact work on the blade: -lambda radially, -mu lambda tangentially (braking);
    # the physical correction's factor (1 + xi w h) is per mode, applied on the modal split
    dq = (q[2:] - q[:-2]) / 2
    w_contact = -lam_step * (dq * (blade.radial[0] + mu * blade.tangential[0]) * scale).sum(1)
    w_damp = (2 * xi * omega * vel[:, 2:] * dq).sum(1) * 1.0
    work = np.cumsum(w_contact - w_damp)
    e0 = energy[0]
    assert work[-1] < -0.05 * e0  # contact and damping did take energy out
    assert abs(dub @ lam_step) > 0.01 * e0  # the normal force did work (impacts)
    assert abs(dvb @ lam_step) > 0  # so did friction
    balance = energy[1:] - work
    assert np.abs(balance - e0).max() < 0.01 * e0


def test_action_and_reaction_on_a_flexible_casing():
    # one blade against the synthetic ring's two modes: the physical forces on the casing at
    # the contact point and on the blade tip are equal and opposite (Newton's third law)
    ring = reduced_interface(disk_modes(), casing_modes()).casing
    blade = one_blade(theta=0.05)
    face = interface(ring, blade)
    h = 1e-5
    run = _run(face, method="lcp", step=h, duration=0.03, output_rate=1 / h, friction=0.5,
               initial_velocity=np.array([0.0, 0.0, 25.0, 4.0]), speed=0.0)
    assert run.stats["contact_steps"] > 3
    r, _, _ = _residual_forces(run, face, h, "lcp")
    touching = run.normal_force[2:, 0] > 0
    tip = np.vstack([blade.radial, blade.tangential])
    f_blade = np.linalg.solve(tip.T, r[touching, 2:].T).T
    # the casing patterns at the contact angle beta = theta + v_b / R_b (speed 0)
    vt = run.q[1:-1][touching, 2:] @ blade.tangential[0]
    beta = blade.angles[0] + vt / blade.radius
    k = face.k
    alpha = 0.47  # synthetic ring: v = alpha cos, u = -alpha sin / k (tests/rom/synthetic)
    rows = np.stack([np.stack([alpha * np.cos(k * beta), alpha * np.sin(k * beta)], -1),
                     np.stack([-alpha * np.sin(k * beta) / k, alpha * np.cos(k * beta) / k],
                              -1)], axis=1)  # (n, 2 [radial, tangential], 2 modes)
    f_casing = np.linalg.solve(np.transpose(rows, (0, 2, 1)), r[touching, :2][..., None])[..., 0]
    scale = np.abs(f_blade).max()
    # Hermite interpolation of the ring between nodes: relative error O((2 pi/40)^4 k^4)
    np.testing.assert_allclose(f_casing, -f_blade, atol=5e-3 * scale)
    assert np.all(f_casing[:, 0] > 0)  # the casing is pushed outward
    assert np.all(f_casing[:, 1] > 0)  # and dragged forward (counter-clockwise)


def test_penalty_force_follows_the_penetration():
    blade = one_blade()
    face = interface(rigid_casing(), blade)
    kp, h = 1e6, 2e-6
    run = _run(face, method="penalty", penalty_stiffness=kp, step=h, duration=0.02,
               output_rate=1 / h, friction=0.2, initial_velocity=np.array([0, 0, 20.0, 5.0]))
    lam, gap = run.normal_force[:, 0], run.gap[:, 0]
    assert lam.max() > 0 and gap.min() < 0
    # lambda_n = k_p max(-g_n, 0) of the state q_n (applied as the force of step n)
    np.testing.assert_allclose(lam, kp * np.maximum(-gap, 0), rtol=1e-9, atol=1e-9 * lam.max())
    # and it is the force the modal dynamics felt during step n: residual of step n
    force, _, _ = _residual_forces(run, face, h, "penalty")
    tip = np.vstack([blade.radial, blade.tangential])
    f = np.linalg.solve(tip.T, force[:, 2:].T).T
    np.testing.assert_allclose(-f[:, 0], lam[1:-1], atol=1e-7 * lam.max())  # round-off of /h^2


def test_divergent_run_stops_early_without_nan():
    face = interface(rigid_casing(), one_blade())
    run = _run(face, clearance=1.0, divergence_amplitude=1e-3, duration=1.0,
               initial_velocity=np.array([0, 0, 5.0, 0]))
    assert run.status == "diverged"
    assert run.stats["steps"] < run.stats["steps_requested"]
    assert np.all(np.isfinite(run.q)) and np.abs(run.q[-1]).max() > 0
    assert run.stats["max_amplitude_disk"] > 1e-3


def test_lagrange_without_physical_flexibility_is_the_exact_complementarity():
    # without the physical block of M^-1 the multipliers are the basis's own, W = G diag(a)
    # G^T (contact.integrator.lagrange_flexibility): the problem "lcp" solves iteratively, so
    # the two treatments give one trajectory, with the active gaps closed exactly
    disk = one_blade()
    bare = StructureInterface(name="disk", omega=disk.omega, damping=disk.damping,
                              angles=disk.angles, radius=disk.radius, radial=disk.radial,
                              tangential=disk.tangential)
    face = interface(rigid_casing(), bare)
    v0 = np.array([0.0, 0.0, 20.0, 5.0])
    runs = [_run(face, method=m, step=1e-5, duration=0.05, output_rate=1e5,
                 initial_velocity=v0, lcp_tolerance=1e-14 * G0) for m in ("lagrange", "lcp")]
    assert runs[0].stats["contact_steps"] >= 3
    assert runs[0].stats["max_penetration"] < 1e-12 * G0
    np.testing.assert_allclose(runs[0].q, runs[1].q, atol=1e-9 * np.abs(runs[1].q).max())
    np.testing.assert_allclose(runs[0].normal_force, runs[1].normal_force,
                               atol=1e-8 * runs[1].normal_force.max())


def test_cached_columns_equal_the_direct_sum():
    # two implementations of W_ij = c_N,i^T F (c_N,j + mu c_T,j): the row-cached column used
    # in the loop (contact.laws) and the entry-wise sum over each blade's four Hermite dofs
    # (casing rows [radial value; radial slope; tangential value; tangential slope], disk
    # rows [radial; tangential], c_N = -1 on radial dof i, c_T = -1 on tangential dof j)
    from collections import namedtuple

    from contact import laws
    rng = np.random.default_rng(3)
    n, nb, mu = 12, 7, 0.3
    a = rng.standard_normal((4 * n, 4 * n))
    fc = a @ a.T
    b = rng.standard_normal((2 * nb, 2 * nb))
    fb = b @ b.T
    eidx = rng.integers(0, n, nb)
    eidx[0] = n - 1  # wrap-around element
    s = rng.random(nb)
    hw = np.stack([1 - 3 * s**2 + 2 * s**3, s - 2 * s**2 + s**3, 3 * s**2 - 2 * s**3,
                   -s**2 + s**3], axis=1)
    scratch = namedtuple("Scratch", "have xs wcol")(np.zeros(nb, dtype=np.bool_),
                                                    np.zeros(2 * n), np.zeros((nb, nb)))
    for j in range(nb):
        laws._column(j, fc, fb, mu, eidx, hw, scratch, n, nb)

    def dofs(e):
        e1 = (e + 1) % n
        return [e, n + e, e1, n + e1], [2 * n + e, 3 * n + e, 2 * n + e1, 3 * n + e1]

    direct = np.zeros((nb, nb))
    for i in range(nb):
        ri, _ = dofs(eidx[i])
        for j in range(nb):
            rj, tj = dofs(eidx[j])
            cas = hw[i] @ (fc[np.ix_(ri, rj)] + mu * fc[np.ix_(ri, tj)]) @ hw[j]
            direct[i, j] = cas + fb[i, j] + mu * fb[i, nb + j]
    np.testing.assert_allclose(scratch.wcol, direct, rtol=1e-12,
                               atol=1e-12 * np.abs(direct).max())


def test_gaps_follow_the_rotating_blades():
    """No contact (1 m clearance): every output gap is docs/model.md 4.1's
    g_j = g0 + v_c(beta_j) - u_b^j, beta_j = Omega t + theta_j + v_b^j / R_b, with v_c the
    ring's closed-form pattern alpha_c (q_c1 cos k beta + q_c2 sin k beta) (the synthetic
    ring's, tests/rom/synthetic.py) and the blade tips' own interface rows."""
    alpha_c, g0, speed = 0.47, 1.0, 340.0
    face = reduced_interface(disk_modes(k=4), casing_modes(k=4, alpha=alpha_c))
    q0 = np.array([2e-3, -1e-3, 3e-3, 4e-3])
    run = _run(face, speed=speed, clearance=g0, initial_displacement=q0,
               initial_velocity=np.zeros(4), duration=0.02, output_rate=2e4)
    assert run.stats["contact_steps"] == 0
    d = face.disk
    theta = d.angles
    qc, qb = run.q[:, :2], run.q[:, 2:]
    ub, vb = qb @ d.radial.T, qb @ d.tangential.T                     # (n, N)
    beta = speed * run.time[:, None] + theta[None, :] + vb / d.radius
    vc = alpha_c * (qc[:, :1] * np.cos(4 * beta) + qc[:, 1:] * np.sin(4 * beta))
    expected = g0 + vc - ub
    # Hermite interpolation of cos(4 theta) on 40 elements: relative error ~ (k h)^4 / 384
    # = 4e-4 (h = 2 pi / 40); leaving out the v_b / R_b term would cost 6e-3 here
    scale = alpha_c * np.abs(qc).max()
    np.testing.assert_allclose(run.gap, expected, rtol=0, atol=1e-3 * scale)
    # a blade that turned the other way would be off by the casing pattern itself
    wrong = g0 + alpha_c * (qc[:, :1] * np.cos(4 * (beta - 2 * speed * run.time[:, None]))
                            + qc[:, 1:] * np.sin(4 * (beta - 2 * speed * run.time[:, None])))
    assert np.abs(run.gap - (wrong - ub)).max() > 0.2 * scale


@pytest.mark.parametrize("method, basis", [("lagrange", "craig-bampton"), ("lcp", "pair"),
                                           ("penalty", "craig-bampton")])
def test_energy_audit_closes(method, basis):
    # central differences conserve E_{n-1/2} = 1/2 sum(((q_n - q_{n-1})/h)^2 + w^2 q_n q_{n-1})
    # up to the work of the applied forces (contact.kernel.integrate): a discrete identity,
    # so E - E0 = pulse + normal + friction - damping to round-off, on the paper's beam model
    # rubbing near its critical speed (five revolutions at 335 rad/s)
    from contact.plan import pulse_amplitude
    from modalrub.loading import parse_case
    from modalrub.stages._modes_beam import compute
    from rom import build_interface
    disk, casing = compute(parse_case("", "case.toml"))
    face = build_interface(disk, casing, basis=basis)
    pulse = pulse_amplitude(face, run_settings(clearance=G0, friction=0.1))
    run = _run(face, method=method, speed=335.0, friction=0.1, step=1e-6,
               duration=5 * 2 * np.pi / 335.0, output_rate=2e4, pulse_amplitude=pulse,
               energy=True)
    e = run.energy
    energy = e[:, 0] + e[:, 1]
    work = e[:, 5] + e[:, 3] + e[:, 4] - e[:, 2]
    assert run.stats["contact_steps"] > 0
    assert np.abs(energy - energy[0] - work).max() < 1e-9 * energy.max()
    assert e[-1, 2] > 0 and e[-1, 5] > 0  # damping took energy out, the pulse put it in


def test_pulse_shorter_than_a_step_keeps_its_impulse():
    # the pulse F over tau moves a damped oscillator by the impulse response
    # F tau / w_d exp(-xi w t) sin(w_d t) (closed form, tau << 1/w); a step of 4 tau, within
    # the stability limit, applies it at the first step with that impulse instead of dropping it
    face = reduced_interface(disk_modes(), casing_modes())
    w, xi = face.casing.omega[0], face.casing.damping[0]
    wd = w * np.sqrt(1 - xi**2)
    tau, force = 1e-5, 1e3
    t = np.linspace(0.0, 0.01, 20001)
    peak = (force * tau / wd * np.exp(-xi * w * t) * np.sin(wd * t)).max()
    h = 4 * tau
    run = _run(face, clearance=1.0, step=h, duration=0.01, output_rate=1 / h,
               pulse_amplitude=force, pulse_duration=tau)
    assert np.abs(run.q[:, 0]).max() == pytest.approx(peak, rel=0.02)


def test_exact_scheme_is_the_damped_oscillator_at_any_step():
    # the exact propagator (contact.plan.scheme_coefficients): without contact, each mode
    # is the closed-form damped oscillator from (q0, v0) to round-off, even at a step 3 times
    # the central scheme's stability limit 2 / omega_max
    face = reduced_interface(disk_modes(), casing_modes())
    omega = np.concatenate([face.casing.omega, face.disk.omega])
    xi = np.concatenate([face.casing.damping, face.disk.damping])
    q0 = np.array([1e-3, -2e-3, 3e-3, 1e-3])
    v0 = np.array([0.5, 0.0, -1.0, 2.0])
    h = 3 * 2 / omega.max()
    run = _run(face, clearance=1.0, step=h, duration=200 * h, output_rate=1 / h,
               initial_displacement=q0, initial_velocity=v0, scheme="exact", method="lcp")
    assert run.stats["contact_steps"] == 0 and run.stats["steps"] == 200
    t = run.time[:, None]
    sigma, wd = xi * omega, omega * np.sqrt(1 - xi**2)
    exact = np.exp(-sigma * t) * (q0 * np.cos(wd * t) + (v0 + sigma * q0) / wd
                                  * np.sin(wd * t))
    assert np.abs(run.q - exact).max() < 1e-12 * np.abs(q0).max()
    with pytest.raises(StepTooLarge):  # the same step with the central scheme
        _run(face, clearance=1.0, step=h, duration=200 * h)


def test_exact_scheme_constant_force_is_exact():
    # a constant modal force f from rest (the pulse, held for the whole run): the response
    # is the closed form f / w^2 (1 - e^{-sigma t} (cos wd t + sigma / wd sin wd t))
    face = reduced_interface(disk_modes(), casing_modes())
    omega = np.concatenate([face.casing.omega, face.disk.omega])
    xi = np.concatenate([face.casing.damping, face.disk.damping])
    h = 2 / omega.max()
    run = _run(face, clearance=1.0, step=h, duration=100 * h, output_rate=1 / h,
               pulse_amplitude=1.0, pulse_duration=1.0, scheme="exact", method="lcp")
    f = np.asarray(face.pulse, float)  # pulse_scale is 1 for a pulse longer than a step
    t = run.time[:, None]
    sigma, wd = xi * omega, omega * np.sqrt(1 - xi**2)
    exact = f / omega**2 * (1 - np.exp(-sigma * t) * (np.cos(wd * t) + sigma / wd
                                                       * np.sin(wd * t)))
    scale = np.abs(exact).max()
    assert scale > 0
    assert np.abs(run.q - exact).max() < 1e-10 * scale


@pytest.mark.parametrize("method", ["lagrange", "lcp"])
def test_a_run_in_stretches_is_the_run_in_one(method):
    # Integration.advance resumes where it stopped: a run cut into uneven stretches gives the
    # one-stretch run bit for bit (histories, statistics)
    from contact.integrator import Integration
    blade = one_blade()
    face = interface(rigid_casing(), blade)
    plan = make_plan(face, speed=340.0, clearance=G0, friction=0.4, method=method, step=1e-5,
                     duration=0.03, output_rate=3e4, pulse_amplitude=0.0,
                     pulse_duration=1e-4, divergence_amplitude=0.05,
                     initial_velocity=np.array([0.0, 0.0, 20.0, 5.0]))
    whole = simulate(face, plan)
    parts = Integration(face, plan)
    for last in (1, 7, 8, 1000, 1001, 2345, plan.n_steps + 10):
        parts.advance(last)
    assert parts.finished
    parts.advance(plan.n_steps + 20)  # a finished run: nothing more, no output twice
    parts.close()
    cut = parts.run()
    assert whole.stats["contact_steps"] >= 3
    for name in ("time", "q", "gap", "normal_force", "amplitude"):
        np.testing.assert_array_equal(getattr(cut, name), getattr(whole, name), err_msg=name)
    assert cut.stats == whole.stats
    # closed early: the run ends at that step with its output, and goes no further
    early = Integration(face, plan)
    early.advance(1234)
    early.close()
    early.advance(plan.n_steps)
    r = early.run()
    assert early.finished and r.stats["steps"] == 1234 and r.time[-1] == 1234 * plan.step
    np.testing.assert_array_equal(r.q[:-1], whole.q[:r.q.shape[0] - 1])


def test_exact_scheme_refuses_what_it_cannot_integrate():
    # the pair basis of a model with a mass matrix under lagrange takes the paper's physical
    # correction, whose h^2 response is the central scheme's; a mode at critical damping has
    # no underdamped propagator
    from contact.plan import SchemeUnfit, lagrange_correction

    face = reduced_interface(disk_modes(), casing_modes())
    assert lagrange_correction(face) == "physical"
    with pytest.raises(SchemeUnfit, match="physical correction"):
        _run(face, scheme="exact")
    assert _run(face, scheme="exact", method="lcp").stats["steps"] > 0
    over = dataclasses.replace(face, casing=dataclasses.replace(
        face.casing, damping=np.array([1.0, 0.01])))
    with pytest.raises(SchemeUnfit, match="damping ratio below 1"):
        _run(over, scheme="exact", method="lcp")
