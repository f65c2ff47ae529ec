"""The command line: help for every command, one-line errors with exit status 2."""

import subprocess
import sys

import pytest

from modalrub.cli import main

COMMANDS = ["run", "status", "clean", "show", "schema"]


def _modalrub(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "modalrub.cli", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_answers_help(command, capsys):
    with pytest.raises(SystemExit) as info:
        main([command, "--help"])
    assert info.value.code == 0
    assert "usage: modalrub " + command in capsys.readouterr().out


@pytest.mark.parametrize(
    "text, expected",
    [
        ("[contact]\nfrictoin = 0.2\n",
         "contact.frictoin: unknown key (did you mean 'friction'?)"),
        ("[disk]\nn_blades = 'twenty'\n",
         "disk.n_blades: expected an integer in [5, 400], got 'twenty'"),
        ("[disk]\ndamping = 1.5\n", "disk.damping: expected a number in [0.0, 1.0], got 1.5"),
    ],
)
def test_bad_case_is_one_line_exit_2_nothing_written(tmp_path, text, expected):
    case = tmp_path / "bad"
    case.mkdir()
    (case / "case.toml").write_text(text)
    for command in ("run", "status", "show"):
        res = _modalrub(command, str(case))
        assert res.returncode == 2
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1, res.stderr
        assert lines[0] == f"modalrub: {case / 'case.toml'}: {expected}"
        assert "Traceback" not in res.stderr
    assert sorted(p.name for p in case.iterdir()) == ["case.toml"]


def test_missing_case_file(tmp_path):
    res = _modalrub("run", str(tmp_path / "nowhere"))
    assert res.returncode == 2
    assert res.stderr.strip() == f"modalrub: {tmp_path / 'nowhere'}: no such case file"


def test_schema_prints_every_section():
    res = _modalrub("schema")
    assert res.returncode == 0
    for section in ("[model]", "[disk]", "[casing]", "[contact]", "[time]", "[study]"):
        assert f"## {section}" in res.stdout
