"""Small demo towns shared by the demo tests (built once per session: each takes about a second)."""

from __future__ import annotations

import pytest

from lmpath.demo import Town, make_town

SMALL = (400.0, 300.0)


@pytest.fixture(scope="session", params=["grid", "suburb", "industrial"])
def town(request: pytest.FixtureRequest) -> Town:
    """One small town per layout, seed 7."""
    return make_town(7, layout=request.param, size_m=SMALL)


@pytest.fixture(scope="session")
def default_town() -> Town:
    """The default town: seed 0, grid, 600 m x 400 m at 0.5 m."""
    return make_town()
