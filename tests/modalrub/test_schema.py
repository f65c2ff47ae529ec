"""The case format: defaults, validation messages, the generated reference."""

from pathlib import Path

import pytest

from modalrub.schema import SECTIONS, CaseError, load_case, parse_case, reference_markdown

ROOT = Path(__file__).resolve().parents[2]


def test_defaults_are_the_papers_table_1():
    case = parse_case("")
    # MODEL.md section 2, Table 1 of Legrand et al. (2009)
    assert case.disk.n_blades == 22
    assert case.disk.tip_radius == 0.4795
    assert case.casing.radius == 0.4895
    assert (case.disk.young, case.casing.young) == (210e9, 70e9)
    assert (case.disk.density, case.casing.density) == (7800.0, 2800.0)
    assert (case.disk.damping, case.casing.damping) == (0.005, 0.03)
    assert case.excitation.pulse_duration == 1e-4
    # the clearance at rest is R_c - R_b (MODEL.md 4.1)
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
        ("[study]\nspeeds = [300, -1]\n", "study.speeds", "a list of numbers"),
        ("[disk]\nhub_radius = 0.4\n", "disk.hub_radius", "root radius"),
        ("contact = 3\n", "contact", "expected a table"),
        ("[contact\n", "", "not valid TOML"),
    ],
)
def test_bad_input_names_file_key_and_expectation(text, key, words):
    with pytest.raises(CaseError) as info:
        parse_case(text, "cases/x/case.toml")
    err = info.value
    assert err.key == key
    assert words in str(err)
    assert str(err).startswith("cases/x/case.toml: ")
    assert "\n" not in str(err)


def test_speeds_range_and_list():
    case = parse_case("[study]\nspeed_start = 300.0\nspeed_stop = 400.0\nspeed_count = 5\n")
    assert case.speeds() == (300.0, 325.0, 350.0, 375.0, 400.0)
    case = parse_case("[study]\nspeeds = [310, 320.5]\n")
    assert case.speeds() == (310.0, 320.5)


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
