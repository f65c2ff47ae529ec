"""Fixtures of the post tests: the synthetic results of :mod:`tests.post.synthetic`."""

from __future__ import annotations

import pytest

from tests.post.synthetic import make_casing, make_disk, make_history, make_sweep


@pytest.fixture(scope="session")
def casing():
    return make_casing()


@pytest.fixture(scope="session")
def disk():
    return make_disk()


@pytest.fixture(scope="session")
def history():
    return make_history()


@pytest.fixture(scope="session")
def sweep():
    return make_sweep()
