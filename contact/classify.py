"""Motion classification of one run (the rules and their justification: docs/contact.md).

From the outputs of a run, over its last part (``tail`` of the duration):

1. ``divergent``: the run was stopped at the divergence threshold, or the amplitude envelope
   grows over the tail by more than ``growth_factor`` (fitted exponential rate times the tail
   length > ln growth_factor) while blades still touch.
2. ``damped``: no blade touches during the tail. Without contact the two structures are free,
   linear and damped (xi > 0), so the motion can only decay.
3. ``permanent_contact``: blades touch during the tail, N/k is an integer, every blade is
   either in contact nearly all the tail or nearly never (duty within ``duty_band`` of 1 or
   0), and the disk is static in its rotating frame (the disk coordinates' standard
   deviation over the tail below ``static_tolerance`` of their mean magnitude).
4. ``sustained``: blades touch during the tail and the envelope stays bounded.

The amplitude is the radial one, in metres: the larger of the casing's largest radial
displacement at its interface points and the blades' largest radial tip displacement (the
integrator records both at every output, whatever the basis); the envelope is its running
maximum over windows of ``window`` seconds (the caller's: contact.sweep takes the longer of a
period of the slower pair and a revolution, so that a standing wave's beating does not read
as growth or decay).

A verdict near a rule's threshold is flagged (``confidence`` = "low", with the reason): a tail
growth factor within a factor 1.5 of ``growth_factor`` either way, or contact in fewer than
``few_contacts`` of the tail's output samples (a run whose last impacts are dying out), or a
tail shorter than ten envelope windows (a run too short to decide).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["TAIL", "Classification", "blade_harmonics", "classify", "envelope", "pattern",
           "tail_start"]

TAIL = 0.3  # the fraction of a run, at its end, that its class and levels are judged on


@dataclass(frozen=True)
class Classification:
    """motion, fitted tail growth rate (1/s), contact duty over the tail, whole-run contact
    fraction (of output samples with a contact force)."""

    motion: str
    growth_rate: float
    tail_contact: float
    contact_fraction: float
    static_disk: bool
    blade_duty_min_max: tuple
    tail_amplitude: float = 0.0
    confidence: str = "high"
    reason: str = ""
    near_threshold: bool = False  # the tail's growth or its contact near a rule's threshold


def envelope(time: np.ndarray, amplitude: np.ndarray, window: float):
    """Window maxima of ``amplitude``: (centre times, maxima), windows of ``window`` s."""
    if time.size < 2:
        return time.copy(), amplitude.copy()
    dt = time[1] - time[0]
    per = max(1, int(round(window / dt)))
    count = amplitude.size // per
    if count == 0:
        return time[:1], amplitude.max(keepdims=True)
    a = amplitude[:count * per].reshape(count, per).max(axis=1)
    t = time[:count * per].reshape(count, per).mean(axis=1)
    return t, a


def classify(*, time: np.ndarray, q: np.ndarray, amplitude: np.ndarray,
             normal_force: np.ndarray, status: str, n_blades: int, k: int, window: float,
             tail: float = TAIL, growth_factor: float = 2.0, duty_band: float = 0.05,
             static_tolerance: float = 0.05, few_contacts: float = 0.01) -> Classification:
    """Classify a run (module docstring).

    Parameters
    ----------
    time : (n,) s; q : (n, 4) pair coordinates; normal_force : (n, N) N.
    amplitude : (n,) m, the radial amplitude (module docstring).
    status : the run's status ("completed", "diverged", "nonfinite").
    window : s, envelope window.
    """
    touching = normal_force > 0.0
    any_touch = touching.any(axis=1)
    contact_fraction = float(any_touch.mean()) if any_touch.size else 0.0
    amp = np.asarray(amplitude, dtype=float)
    start = tail_start(time, tail)
    in_tail = time >= start
    tail_touch = float(any_touch[in_tail].mean()) if in_tail.any() else 0.0
    et, ea = envelope(time[in_tail], amp[in_tail], window)
    good = ea > 0
    if good.sum() >= 3:
        rate = float(np.polyfit(et[good], np.log(ea[good]), 1)[0])
    else:
        rate = 0.0
    duty = touching[in_tail].mean(axis=0) if in_tail.any() else np.zeros(n_blades)
    qd = q[in_tail, 2:]
    mean = np.abs(qd.mean(axis=0))
    static = bool(qd.shape[0] > 1 and np.all(qd.std(axis=0) <= static_tolerance
                                             * max(float(np.hypot(*mean)), 1e-300)))
    span = time[-1] - start if time.size else 0.0
    if status != "completed":
        motion = "divergent"
    elif tail_touch == 0.0:
        motion = "damped"
    elif rate * span > np.log(growth_factor):
        motion = "divergent"
    elif (n_blades % k == 0 and duty.max() >= 1 - duty_band
          and np.all((duty <= duty_band) | (duty >= 1 - duty_band)) and static):
        motion = "permanent_contact"
    else:
        motion = "sustained"
    reasons = []
    near = False
    if status == "completed" and tail_touch > 0:
        factor = float(np.exp(np.clip(rate * span, -700, 700)))
        if growth_factor / 1.5 < factor < growth_factor * 1.5:
            reasons.append(f"tail growth factor {factor:.2f} near the divergence rule's "
                           f"{growth_factor:g}")
            near = True
        if tail_touch < few_contacts:
            reasons.append(f"contact in only {100 * tail_touch:.2g}% of the tail")
            near = True
    if status == "completed" and span < 10 * window:
        reasons.append(f"tail of {span:.3g} s shorter than ten envelope windows "
                       f"({10 * window:.3g} s): a run too short to decide")
    tail_amp = float(amp[in_tail].max()) if in_tail.any() else 0.0
    return Classification(motion=motion, growth_rate=rate, tail_contact=tail_touch,
                          contact_fraction=contact_fraction, static_disk=static,
                          blade_duty_min_max=(float(duty.min()), float(duty.max())),
                          tail_amplitude=tail_amp, confidence="low" if reasons else "high",
                          reason="; ".join(reasons), near_threshold=near)


def tail_start(time: np.ndarray, tail: float = TAIL) -> float:
    """s, where a run's tail, the last ``tail`` of its duration, starts (0 for no outputs)."""
    return float(time[-1] - tail * (time[-1] - time[0])) if len(time) else 0.0


def blade_harmonics(values: np.ndarray, *, tail: float = TAIL, mean: bool = True) -> np.ndarray:
    """(N // 2 + 1,) shares of the spatial harmonics h = 0 .. N/2 of a blade field over the
    run's tail: ``values`` (n, N), one column per blade, blades equally spaced (the gaps or
    the contact forces of a run, rotating frame). At each output the field over the N blades
    is split into its harmonics (a real DFT: h and N - h are one pattern, h nodal diameters
    round the disk); the share of h is its power summed over the tail's last ``tail`` of the
    outputs, divided by the total. ``mean`` False leaves h = 0 out (its share 0): for the gaps,
    whose mean over the blades holds the clearance. All zeros where the field is zero."""
    values = np.asarray(values, dtype=float)
    n, nb = values.shape
    start = min(int(np.floor((1.0 - tail) * n)), max(n - 1, 0))
    spectrum = np.fft.rfft(values[start:], axis=1)  # (tail, N // 2 + 1)
    power = np.abs(spectrum) ** 2
    # the one-sided spectrum counts h and N - h once: twice the power, except h = 0 and N/2
    weight = np.full(power.shape[1], 2.0)
    weight[0] = 1.0
    if nb % 2 == 0:
        weight[-1] = 1.0
    total = (power * weight).sum(axis=0)
    if not mean:  # and no pattern where the rest is the transform's round-off of the mean
        total[1:] = np.where(total[1:].sum() > 1e-24 * total[0], total[1:], 0.0)
        total[0] = 0.0
    s = total.sum()
    return total / s if s > 0 else np.zeros_like(total)


def pattern(shares: np.ndarray, *, top: int = 3, floor: float = 0.05) -> str:
    """The leading harmonics of :func:`blade_harmonics` as words: "2 (86%), 3 (7%), 4 (5%)"
    (at most ``top``, each at least ``floor`` of the total; "" where there is none)."""
    order = np.argsort(-np.asarray(shares), kind="stable")[:top]
    return ", ".join(f"{int(h)} ({100 * shares[h]:.0f}%)" for h in order
                     if shares[h] >= floor)
