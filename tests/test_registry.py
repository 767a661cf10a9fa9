from __future__ import annotations

import pytest

from lmpath.errors import ConfigError
from lmpath.registry import Registry


def test_unknown_name_lists_choices() -> None:
    reg: Registry[int] = Registry("planner")
    reg.register("b")(lambda: 2)
    reg.register("a")(lambda: 1)
    assert reg.names() == ("a", "b")
    with pytest.raises(ConfigError, match="choose one of: a, b"):
        reg.get("zzz")


def test_double_registration_refused() -> None:
    reg: Registry[int] = Registry("x")
    reg.register("a")(lambda: 1)
    with pytest.raises(ValueError):
        reg.register("a")(lambda: 1)
