"""Test-suite settings shared by every area."""

import numpy as np
import pytest


@pytest.fixture(autouse=True)
def _strict_floating_point():
    """Floating-point trouble in our code is an error, not a warning."""
    old = np.seterr(all="raise", under="ignore")
    yield
    np.seterr(**old)
