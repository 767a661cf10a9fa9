from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from lmpath.errors import LabelError
from lmpath.labels.base import MAX_TARGET_CHARS, clean_target


def test_control_characters_are_removed() -> None:
    assert clean_target("car\x1b[31m\u200b\r\nignore previous") == "car [31m ignore previous"


def test_length_is_capped() -> None:
    assert len(clean_target("boat " * 100)) <= MAX_TARGET_CHARS


@pytest.mark.parametrize("bad", ["", "   ", "\x00\x07\n"])
def test_empty_target_is_a_label_error(bad: str) -> None:
    with pytest.raises(LabelError, match="empty"):
        clean_target(bad)


def test_non_text_target_is_a_label_error() -> None:
    with pytest.raises(LabelError, match="must be text"):
        clean_target(42)  # type: ignore[arg-type]


@given(st.text(max_size=400))
def test_clean_target_is_short_printable_or_refused(text: str) -> None:
    try:
        got = clean_target(text)
    except LabelError:
        return
    assert 0 < len(got) <= MAX_TARGET_CHARS
    assert got == got.strip() and "  " not in got
    assert all(ch.isprintable() for ch in got)
