from __future__ import annotations

from lmpath.vocabulary import LABEL_CLASSES, SurfaceClass, classes_for, normalise_label


def test_normalise() -> None:
    assert normalise_label("  Parking-Lot. ") == "parking lot"


def test_plural_and_unknown() -> None:
    assert classes_for("roads") == (SurfaceClass.ROAD,)
    assert classes_for("volcano") is None


def test_every_key_is_normalised() -> None:
    assert all(normalise_label(k) == k for k in LABEL_CLASSES)
