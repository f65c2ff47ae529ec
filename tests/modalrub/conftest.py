"""Shared fixtures of the driver tests: a case run by the fake stages of fake_stages.py."""

import pytest

from modalrub import driver
from modalrub.loading import load_case

from . import fake_stages


@pytest.fixture
def case(tmp_path, monkeypatch):
    monkeypatch.setattr(driver, "stages_for", lambda case: list(fake_stages.STAGES))
    d = tmp_path / "demo"
    d.mkdir()
    (d / "case.toml").write_text("[contact]\nfriction = 0.1\n")
    return load_case(d)
