"""Motion classification rules (contact/classify.py, docs/contact.md) on constructed runs."""

import numpy as np
import pytest

from contact.classify import classify, envelope

T = np.linspace(0.0, 2.0, 4001)
W = 500.0  # rad/s, a mode's frequency
N, K = 22, 2


def _q(amplitude, static_disk=False):
    q = np.zeros((T.size, 4))
    q[:, 0] = amplitude * np.cos(W * T)
    q[:, 1] = amplitude * np.sin(W * T)
    if static_disk:
        q[:, 2:] = [0.01, 0.005]
    else:
        q[:, 2] = amplitude * np.cos(0.7 * W * T)
    return q


def _classify(q, force, status="completed"):
    # radial amplitude of a pair basis: pattern peak (m per unit coordinate) times |q|
    amplitude = np.maximum(0.47 * np.hypot(q[:, 0], q[:, 1]), 0.03 * np.hypot(q[:, 2], q[:, 3]))
    return classify(time=T, q=q, amplitude=amplitude, normal_force=force, status=status,
                    n_blades=N, k=K, window=4 * np.pi / W)


def test_no_contact_in_the_tail_is_damped():
    force = np.zeros((T.size, N))
    force[:50, 3] = 1e3  # impacts right after the pulse only
    c = _classify(_q(0.02 * np.exp(-5 * T)), force)
    assert c.motion == "damped" and c.tail_contact == 0.0
    assert abs(c.growth_rate + 5) < 0.5  # the fitted rate is the decay exp(-5 t)


def test_growth_with_contact_is_divergent():
    force = np.zeros((T.size, N))
    force[::7, 5] = 1e3
    assert _classify(_q(1e-3 * np.exp(2 * T)), force).motion == "divergent"
    # a run stopped at the threshold is divergent whatever its envelope
    assert _classify(_q(np.full(T.size, 1e-3)), force, "diverged").motion == "divergent"


def test_bounded_intermittent_contact_is_sustained():
    force = np.zeros((T.size, N))
    force[::7, :] = 1e3  # every blade touches now and then
    c = _classify(_q(np.full(T.size, 0.02)), force)
    assert c.motion == "sustained"
    assert abs(c.growth_rate) < 0.1


def test_same_blades_always_touching_static_disk_is_permanent_contact():
    force = np.zeros((T.size, N))
    force[:, ::11] = 500.0  # N/k = 11: blades 0 and 11 pressed all the time
    c = _classify(_q(np.full(T.size, 0.02), static_disk=True), force)
    assert c.motion == "permanent_contact"
    # the same pattern with a vibrating disk is not permanent contact
    assert _classify(_q(np.full(T.size, 0.02)), force).motion == "sustained"


def test_envelope_window_maxima():
    t = np.linspace(0, 1, 1001)
    a = np.abs(np.sin(20 * np.pi * t))
    et, ea = envelope(t, a, 0.1)
    assert et.size == 10 and np.all(ea > 0.99)


def test_blade_harmonics_of_known_patterns_are_their_powers():
    # gaps = clearance + a 2-diameter wave travelling round the blades + a standing
    # 4-diameter pattern: the shares are the patterns' powers (closed form: a cosine of
    # amplitude A over N blades has power N A^2 / 2 whatever its phase), the mean left out
    from contact.classify import blade_harmonics, pattern

    n = 22
    theta = 2 * np.pi * np.arange(n) / n
    t = np.linspace(0.0, 1.0, 200)[:, None]
    a2, a4 = 3e-3, 1e-3
    gaps = 0.01 + a2 * np.cos(2 * theta - 40 * t) + a4 * np.sin(4 * theta)
    shares = blade_harmonics(gaps, mean=False)
    expected = np.zeros(n // 2 + 1)
    expected[2], expected[4] = a2**2 / (a2**2 + a4**2), a4**2 / (a2**2 + a4**2)
    assert shares == pytest.approx(expected, abs=1e-12)
    assert shares.sum() == pytest.approx(1.0, rel=1e-12)
    assert pattern(shares) == "2 (90%), 4 (10%)"
    # with the mean: the clearance's share is its power against the waves'
    with_mean = blade_harmonics(gaps)
    p0, pw = n * 0.01**2, n * (a2**2 + a4**2) / 2
    assert with_mean[0] == pytest.approx(p0 / (p0 + pw), rel=1e-9)
    # the even N's alternating pattern h = N/2 is counted once, like h = 0
    alternating = np.cos(np.pi * np.arange(n))[None, :] * np.ones((5, 1))
    assert blade_harmonics(alternating)[n // 2] == pytest.approx(1.0)


def test_blade_harmonics_only_of_the_tail_and_none_without_a_pattern():
    from contact.classify import blade_harmonics, pattern

    n = 10
    theta = 2 * np.pi * np.arange(n) / n
    early = np.cos(3 * theta) * np.ones((70, 1))  # the first 70% of the outputs
    late = np.cos(1 * theta) * np.ones((30, 1))
    shares = blade_harmonics(np.vstack([early, late]), tail=0.3)
    assert shares[1] == pytest.approx(1.0) and shares[3] == pytest.approx(0.0, abs=1e-20)
    uniform = np.full((20, n), 0.01)  # every blade alike: no pattern but the mean
    assert not blade_harmonics(uniform, mean=False).any()
    assert pattern(blade_harmonics(uniform, mean=False)) == ""
    assert not blade_harmonics(np.zeros((20, n))).any()
