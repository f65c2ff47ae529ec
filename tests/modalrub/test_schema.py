"""The case format: defaults, validation messages, the generated reference."""

import math
from pathlib import Path

import pytest

from modalrub.checks import STEP_RATES, check_run_size, sweep_estimate
from modalrub.errors import CaseError
from modalrub.loading import load_case, parse_case
from modalrub.reference import reference_markdown
from modalrub.schema import SECTIONS

ROOT = Path(__file__).resolve().parents[2]


def test_defaults_are_the_papers_table_1():
    case = parse_case("")
    # docs/model.md section 2, Table 1 of Legrand et al. (2009)
    assert case.disk.n_blades == 22
    assert case.disk.tip_radius == 0.4795
    assert case.casing.radius == 0.4895
    assert (case.disk.young, case.casing.young) == (210e9, 70e9)
    assert (case.disk.density, case.casing.density) == (7800.0, 2800.0)
    assert (case.disk.damping, case.casing.damping) == (0.005, 0.03)
    assert case.excitation.pulse_duration == 1e-4
    # the clearance at rest is R_c - R_b (docs/model.md 4.1)
    assert case.contact.clearance == pytest.approx(case.casing.radius - case.disk.tip_radius)


def test_sections_are_frozen():
    case = parse_case("")
    with pytest.raises(AttributeError):
        case.contact.friction = 1.0


@pytest.mark.parametrize(
    "text, key, words",
    [
        ("[contct]\nfriction = 1\n", "contct", "did you mean 'contact'"),
        ("[contact]\nfricton = 1\n", "contact.fricton", "did you mean 'friction'"),
        ("[contact]\nfriction = 'high'\n", "contact.friction", "expected a number"),
        ("[contact]\nfriction = -0.5\n", "contact.friction", "in [0.0, 5.0]"),
        ("[disk]\nn_blades = 22.5\n", "disk.n_blades", "expected an integer"),
        ("[disk]\nn_blades = true\n", "disk.n_blades", "expected an integer"),
        ("[contact]\nmethod = 'magic'\n", "contact.method", "one of 'lagrange'"),
        ("[fem]\nsector = 1\n", "fem.sector", "true or false"),
        ("[model]\nnodal_diameter = 11\n", "model.nodal_diameter", "below N/2"),
        ("[study]\nspeed_start = 400.0\nspeed_stop = 300.0\n", "study.speed_stop",
         "more than study.speed_start"),
        ("[study]\nspeeds = [300, -1]\n", "study.speeds", "a list of numbers > 0"),
        ("[study]\nspeeds = [-300.0, 340.0]\n", "study.speeds",
         "-300 is not a finite number > 0"),
        ("[study]\nspeeds = [0.0]\n", "study.speeds", "0 is not a finite number > 0"),
        ("[study]\nspeeds = ['fast']\n", "study.speeds", "a list of numbers > 0"),
        # no nodal diameter 2 <= k < N/2 exists for N = 3 or 4: the range says so
        ("[disk]\nn_blades = 3\n", "disk.n_blades", "an integer in [5, 400], got 3"),
        ("[disk]\nn_blades = 4\n", "disk.n_blades", "an integer in [5, 400], got 4"),
        ("[model]\nnodal_diameter = 1\n", "model.nodal_diameter", "an integer >= 2, got 1"),
        ("[disk]\nn_blades = 5\n[model]\nnodal_diameter = 3\n", "model.nodal_diameter",
         "in [2, 2]"),
        ("[disk]\nhub_radius = 0.4\n", "disk.hub_radius", "root radius"),
        ("contact = 3\n", "contact", "expected a table"),
        ("[contact\n", "", "not valid TOML"),
    ],
)
def test_bad_input_names_file_key_and_expectation(text, key, words):
    _assert_refused(text, key, words)


def _assert_refused(text, key, words):
    """One line naming the file, the key and what was expected."""
    with pytest.raises(CaseError) as info:
        parse_case(text, "cases/x/case.toml")
    err = info.value
    assert err.key == key
    assert words in str(err)
    assert str(err).startswith("cases/x/case.toml: ")
    assert "\n" not in str(err)


@pytest.mark.parametrize(
    "text, key, words",
    [
        # impossible geometry: a gap longer than the room, tips beyond or in the casing wall
        ("[contact]\nclearance = 1.0\n", "contact.clearance", "= 0.21 m"),
        ("[disk]\ntip_radius = 0.6\n", "disk.tip_radius", "inner radius"),
        ("[disk]\ntip_radius = 0.485\n", "disk.tip_radius", "= 0.4845 m), got 0.485"),
        ("[casing]\nthickness = 0.5\n", "casing.thickness", "less than casing.radius"),
        # in-range values whose combination is absurd
        ("[disk]\nyoung = 1e300\n", "disk.young", "wave speed"),
        ("[casing]\ndensity = 1e-300\n", "casing.young", "casing.density = 1e-300"),
        ("[beam]\nroot_radial_stiffness = 0.0\nroot_tangential_stiffness = 0.0\n"
         "root_rotational_stiffness = 0.0\ncoupling_stiffness = 0.0\n",
         "beam.root_radial_stiffness", "a number > 0"),
        ("[beam]\nroot_rotational_stiffness = 0.0\n", "beam.root_rotational_stiffness",
         "a number > 0"),
        ("[study]\nspeeds = [1e300]\n", "study.speeds", "rim speed"),
        ("[study]\nspeed_start = 10.0\nspeed_stop = 1e5\n", "study.speed_stop", "rim speed"),
        # absurd memory, time or files, refused with the estimate
        # 2e9 revolutions (the cap, time.max_extension = 2) at 300 rad/s, 20 kHz, 51 floats
        ("[time]\nrevolutions = 1e9\n", "time.revolutions", "311 TiB of outputs"),
        ("[time]\nduration = 1e6\n", "time.duration", "of outputs"),
        ("[time]\nstep = 1e-15\n", "time.step", "1.52e+17 time steps"),  # at the cap, 2x
        ("[study]\nspeed_count = 10000\n", "study.speed_count", "GiB of results"),
        # the kick-threshold search: a bracket, and the plain sweep's only
        ('[study]\nkick = "threshold"\nkick_min = 3.0\nkick_max = 2.0\n', "study.kick_max",
         "more than study.kick_min (3)"),
        ('[study]\nkick = "threshold"\n[study.grid]\n"contact.friction" = [0.1, 0.2]\n',
         "study.kick", "expected 'single' with a study grid"),
        # an adaptive map's tolerance: at least the widest coarse interval (5 rad/s) over 2^20
        # (it bisected to adjacent floats and looped before)
        ('[study]\nadaptive = true\nrefine_tolerance = 1e-300\n[study.grid]\n'
         '"contact.friction" = [0.1, 0.2]\n', "study.refine_tolerance",
         "expected at least 4.77e-06 rad/s"),
        ('[time]\nscheme = "exact"\n[contact]\nmethod = "penalty"\n', "time.scheme",
         "expected 'central' with contact.method = 'penalty'"),
    ],
)
def test_absurd_case_is_refused_with_the_key(text, key, words):
    _assert_refused(text, key, words)


def test_documented_ranges_are_the_enforced_ones():
    text = reference_markdown()
    assert "| `nodal_diameter` | int | - | `4` | an integer >= 2 |" in text
    assert "| `n_blades` | int | - | `22` | an integer in [5, 400] |" in text
    assert "| `speeds` | list | speed_unit | `[]` | a list of numbers > 0 |" in text
    parse_case("[disk]\nn_blades = 5\n[model]\nnodal_diameter = 2\n")  # the smallest


def test_run_size_with_the_derived_steps():
    # what the simulate stage checks once the step is known (2.4 us: the default basis)
    case = parse_case("[study]\nspeeds = [1e-300]\n", "cases/x/case.toml")
    with pytest.raises(CaseError, match="time.revolutions: the run at 1e-300 rad/s lasts "):
        check_run_size(case.path, case, [2.4e-6])
    text = "[study]\nspeed_count = 5000\n[time]\nrevolutions = 400.0\noutput_rate = 100.0\n"
    case = parse_case(text, "cases/x/case.toml")  # the case file alone cannot tell
    with pytest.raises(CaseError) as info:
        check_run_size(case.path, case, [2.4e-6] * 5000)
    assert info.value.key == "study.speed_count"
    assert "time steps (5000 speeds, about" in str(info.value)
    estimate = check_run_size(case.path, parse_case(""), [2.4e-6] * 21)
    # at most time.max_extension (2) times 200 revolutions at 300 rad/s, in steps of 2.4 us
    assert estimate["steps"][0] == pytest.approx(2 * 200 * 2 * math.pi / 300 / 2.4e-6)
    assert estimate["disk_bytes"] < 1e9


def test_the_estimate_before_a_sweep_brackets_its_time_by_the_bench_rates():
    from modalrub.checks import _about as about  # its durations' wording

    contact, free = STEP_RATES["craig-bampton"]
    # 21 speeds of 1e7 steps, up to 2e7 each: on 2 workers, from 21e7 / free / 2 s (every
    # step free, the requested length) to 42e7 / contact / 2 s (every step in contact, capped)
    line = sweep_estimate("craig-bampton", 201, [10**7] * 21, [2 * 10**7] * 21, jobs=2)
    low, high = 21e7 / free / 2, 42e7 / contact / 2
    assert line.startswith("21 speeds on craig-bampton (201 modes): 2.1e+08 time steps, up to "
                           "4.2e+08 if every run extends to settle; about ")
    assert f"about {about(low)} to {about(high)} on 2 workers" in line
    # a speed is one worker's: one speed of 1e8 steps at 5 kicks takes 5e8 steps on one
    # worker however many there are; a threshold search's 2 to 8 runs bound the range
    five = sweep_estimate("pair", 2, [10**8], [10**8], jobs=2, runs=(5, 5))
    assert five.startswith("1 speed on pair (2 modes): 5e+08 time steps; about ")
    assert "on 1 worker (" in five
    three = sweep_estimate("pair", 2, [10**8] * 3, [10**8] * 3, jobs=2, runs=(2, 8))
    p_contact, p_free = STEP_RATES["pair"]
    # low: 6e8 steps over 2 workers, but at least one speed's 2e8; high: 24e8 over 2 workers
    assert f"about {about(3e8 / p_free)} to {about(12e8 / p_contact)}" in three
    assert "up to 2.4e+09 if every run extends to settle and every kick is run" in three
    uneven = sweep_estimate("pair", 2, [10**9, 10**6], [10**9, 10**6], jobs=2)
    assert f"to {about(1e9 / p_contact)} on" in uneven  # the longest speed, not the mean
    # a sweep that cannot take ANNOUNCE_SECONDS is not announced; an unknown basis is costed
    # as the full order
    assert sweep_estimate("craig-bampton", 201, [1000] * 3, [2000] * 3, jobs=2) is None
    assert sweep_estimate("cutoff", 500, [10**8], [10**8], jobs=1) == sweep_estimate(
        "full order", 500, [10**8], [10**8], jobs=1).replace("full order", "cutoff")


def test_the_kick_ensembles_size_is_odd_and_counts_in_the_run_size():
    from modalrub.checks import kick_runs

    case = parse_case('[study]\nkick = "ensemble"\nkick_members = 9\n')
    assert kick_runs(case) == kick_runs(case, fewest=True) == 9.0
    assert kick_runs(parse_case('[study]\nkick = "ensemble"\n')) == 5
    # a threshold search: the speed's run, the bracket's top, at most its bottom and the
    # bisection's log2(3 / 0.125) = 4.6 -> 5 halvings (kick_min 1, kick_max 4)
    search = parse_case('[study]\nkick = "threshold"\n')
    assert (kick_runs(search, fewest=True), kick_runs(search)) == (2.0, 1.0 + 2.0 + 5.0)
    with pytest.raises(CaseError, match="study.kick_members: expected one of"):
        parse_case("[study]\nkick_members = 4\n", "cases/x/case.toml")


def test_speeds_range_and_list():
    case = parse_case("[study]\nspeed_start = 300.0\nspeed_stop = 400.0\nspeed_count = 5\n")
    assert case.speeds() == (300.0, 325.0, 350.0, 375.0, 400.0)
    case = parse_case("[study]\nspeeds = [310, 320.5]\n")
    assert case.speeds() == (310.0, 320.5)


def test_speeds_as_fractions_of_the_critical_speed():
    case = parse_case('[study]\nspeed_unit = "critical"\nspeed_start = 0.9\nspeed_stop = 1.1\n'
                      "speed_count = 3\n")
    assert case.speed_values() == pytest.approx((0.9, 1.0, 1.1))
    assert case.speeds(343.58) == pytest.approx((0.9 * 343.58, 343.58, 1.1 * 343.58))
    with pytest.raises(ValueError, match="critical speed"):
        case.speeds()
    # refused at load: fractions beyond the bound (the rim speed is checked once known)
    with pytest.raises(CaseError) as info:
        parse_case('[study]\nspeed_unit = "critical"\nspeeds = [0.5, 1e3]\n')
    assert info.value.key == "study.speeds"


def test_speeds_in_rpm_are_swept_in_rad_per_second():
    # 1 rpm = 2 pi / 60 rad/s: the paper's Omega_ct = 343.58 rad/s is 3281 rpm
    case = parse_case('[study]\nspeed_unit = "rpm"\nspeed_start = 3000\nspeed_stop = 3600\n'
                      "speed_count = 3\n")
    assert case.speed_values() == (3000.0, 3300.0, 3600.0)
    assert case.speeds() == pytest.approx((100 * math.pi, 110 * math.pi, 120 * math.pi),
                                          rel=1e-15)
    # the rim speed bound is in rad/s, and the message says the rpm it came from
    with pytest.raises(CaseError, match=r"got 5e\+06 rpm = 523599 rad/s") as info:
        parse_case('[study]\nspeed_unit = "rpm"\nspeeds = [3000, 5e6]\n')
    assert info.value.key == "study.speeds"


def test_section_digest_follows_content():
    a, b = parse_case(""), parse_case("[contact]\nfriction = 0.2\n")
    assert a.section_digest("disk", "casing") == b.section_digest("disk", "casing")
    assert a.section_digest("contact") != b.section_digest("contact")


def test_every_case_in_cases_is_valid():
    cases = sorted((ROOT / "cases").glob("*/case.toml"))
    assert cases, "no case directories"
    for path in cases:
        load_case(path)


def test_every_key_documented():
    text = reference_markdown()
    for name, cls in SECTIONS.items():
        assert f"## [{name}]" in text
        for field in cls.__dataclass_fields__.values():
            assert field.metadata["doc"], f"{name}.{field.name} has no description"
            assert f"| `{field.name}` |" in text


def test_generated_reference_is_current():
    # docs/case-format.md is `modalrub schema -o docs/case-format.md`
    assert (ROOT / "docs" / "case-format.md").read_text() == reference_markdown() + "\n"


def test_run_size_counts_the_kick_threshold_runs():
    # study.kick = "threshold": the sweep's own run, the two ends of [1, 4] and
    # ceil(log2(3 / 0.125)) = 5 halvings (contact.sweep.kick_threshold): 8 runs per speed
    single = check_run_size("x", parse_case(""), [2.4e-6] * 21)
    kicked = check_run_size("x", parse_case('[study]\nkick = "threshold"\n'), [2.4e-6] * 21)
    assert kicked["steps"][0] == pytest.approx(8 * single["steps"][0])


def test_which_verdicts_auto_checks():
    # rom.basis = "auto" (the default) checks, or runs, the full order on the beam model's
    # plain sweep; anything else says why its verdicts are unchecked (show, the report)
    from modalrub.stages.simulate import checks_reference, unchecked_reason

    beam = parse_case("")
    assert beam.rom.basis == "auto" and checks_reference(beam)
    assert unchecked_reason(beam) is None
    assert unchecked_reason(parse_case('[model]\ntype = "beam-full"\n')) is None  # itself
    cases = {'[rom]\nbasis = "pair"\n': "rom.basis = 'pair' is not checked",
             '[model]\ntype = "fem"\n': "the 2D model has no converged reference",
             '[model]\ntype = "fem"\n[rom]\nbasis = "cutoff"\n': "the 2D model has no",
             '[study.grid]\n"contact.friction" = [0.1, 0.2]\n': "a case with a study grid",
             '[rom]\nbasis = "pair"\n[study.grid]\n"contact.friction" = [0.1]\n':
                 "a case with a study grid"}
    for text, words in cases.items():
        case = parse_case(text)
        assert not checks_reference(case) and words in unchecked_reason(case), text


def test_the_full_order_of_auto_runs_the_penalty_law_on_central_differences():
    # the exact propagator refuses the penalty law (its contact stiffness is explicit), so the
    # full order of rom.basis = "auto" takes the case's central scheme there
    from modalrub.stages.simulate import reference_settings

    assert reference_settings(parse_case("")).scheme == "exact"
    penalty = reference_settings(parse_case('[contact]\nmethod = "penalty"\n'))
    assert penalty.scheme == "central" and penalty.step == 0.0


def test_the_route_keys_of_auto_rerun_the_simulate_stage_alone():
    # "rom" is the basis the modes and rom stages build (auto: Craig-Bampton), "rom.auto"
    # the route keys only the simulate stage reads (modalrub.stages.simulate.STAGE)
    from modalrub.stages import modes, rom, simulate

    auto, cb = parse_case(""), parse_case('[rom]\nbasis = "craig-bampton"\n')
    ratio = parse_case("[rom]\nauto_direct_ratio = 0.0\n")
    assert auto.section_digest("rom") == cb.section_digest("rom") == \
        ratio.section_digest("rom")
    assert len({c.section_digest("rom.auto") for c in (auto, cb, ratio)}) == 3
    assert auto.section_digest("rom") != parse_case('[rom]\nbasis = "pair"\n').section_digest(
        "rom")
    assert "rom.auto" in simulate.STAGE.sections
    assert "rom.auto" not in modes.STAGE.sections + rom.STAGE.sections


def test_a_map_is_bounded_as_a_whole_when_it_runs():
    # a map's total results (100 combinations of the default sweep, 0.657 GiB each at the
    # extension cap: over the 16 GiB of a plain sweep) are refused when it runs, naming
    # study.grid; loading it (show, clean) still works. The same bound holds for a grid
    # given by --set, whose adaptive keys are checked as the case file's are
    from modalrub.grids import check_map, grid_points, with_grid

    text = ('[study.grid]\n"contact.friction" = [' + ", ".join(f"{i / 10:g}" for i in range(10))
            + ']\n"disk.damping" = [' + ", ".join(f"{i / 1000:g}" for i in range(1, 11)) + "]\n")
    case = parse_case(text, "case.toml")
    with pytest.raises(CaseError, match=r"study.grid: the map would write 65.7 GiB of results "
                                        r"\(100 combinations of 21 speeds"):
        check_map(case, grid_points(case))
    check_map(parse_case('[study.grid]\n"contact.friction" = [0.1, 0.2]\n'),
              grid_points(parse_case('[study.grid]\n"contact.friction" = [0.1, 0.2]\n')))
    adaptive = parse_case("[study]\nadaptive = true\nrefine_tolerance = 1e-300\n", "case.toml")
    with pytest.raises(CaseError, match="study.refine_tolerance: expected at least 4.77e-06"):
        with_grid(adaptive, {"contact.friction": [0.1, 0.2]})
