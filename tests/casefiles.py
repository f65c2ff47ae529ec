"""Writing case files in tests: a dict of sections as case.toml text."""


def toml_text(data: dict) -> str:
    """``{"study": {"speeds": [300.0]}, ...}`` as TOML (the subset case files use)."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    return "".join(f"[{name}]\n" + "".join(f"{k} = {value(v)}\n" for k, v in table.items())
                   for name, table in data.items())
