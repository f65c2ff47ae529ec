"""Writing case files in tests: a dict of sections as case.toml text, and a cheap study case."""

# a case whose runs take a fraction of a second: the pair basis, 2 revolutions, 3 speeds
CHEAP = """[rom]
basis = "pair"

[time]
revolutions = 2.0

[study]
speed_start = 320.0
speed_stop = 360.0
speed_count = 3
"""


def toml_text(data: dict) -> str:
    """``{"study": {"speeds": [300.0], "grid": {"contact.friction": [0.1]}}, ...}`` as TOML
    (the subset case files use: a table inside a section, such as ``[study.grid]``, is
    written after the section's keys, a dotted key quoted)."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    def key(k):
        return f'"{k}"' if "." in k else k

    def table(name, t):
        plain = "".join(f"{key(k)} = {value(v)}\n" for k, v in t.items()
                        if not isinstance(v, dict))
        inner = "".join(table(f"{name}.{k}", v) for k, v in t.items() if isinstance(v, dict))
        return f"[{name}]\n{plain}{inner}"

    return "".join(table(name, t) for name, t in data.items())


def run_settings(**changes):
    """The run settings of a case file without keys (the schema's defaults), with
    ``changes`` (contact.plan.RunSettings fields)."""
    import dataclasses

    from modalrub.loading import parse_case
    from modalrub.stages.simulate import settings

    return dataclasses.replace(settings(parse_case("", "case.toml")), **changes)
