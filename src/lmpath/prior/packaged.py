"""The context model shipped in the package: cars, fitted on the two CC-BY 3.0 KIT AIS crops.

``--segmenter context`` without ``[prior] model`` uses :data:`CAR_MODEL` when the target word is
one the offline label table maps to ``car`` (``car``, ``cars``, ``vehicle``, ``automobile``,
``sedan``); for any other word it is a :class:`~lmpath.errors.SegmentationError` that says a model
file must be given (people, boats and the rest were not in its training). A user-given model
always wins. The file was fitted by ``bench/train_context.py --scenes
kit_munich_mos179,kit_munich_munichstreet02_mos90 --images context,visible`` on both images of
each crop (targets erased and visible); provenance and the adoption measurements are in
``docs/model-provenance.md`` and ``bench/RESULTS.md``.

Attribution (CC-BY 3.0): the model is derived from the "KIT AIS Data Set" (Karlsruhe Institute
of Technology, Institute of Photogrammetry and Remote Sensing); see ``models/NOTICE``.

Examples
--------
>>> is_car_word("Cars"), is_car_word("vehicle"), is_car_word("person")
(True, True, False)
>>> packaged_model_for("car").name
'context_car.npz'
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

from lmpath.errors import SegmentationError

#: The packaged car-context model (plain ``.npz``, see :mod:`lmpath.prior.context_model`).
CAR_MODEL = Path(__file__).resolve().parent / "models" / "context_car.npz"
#: The scenes it was fitted on (both images of each).
CAR_SCENES = ("kit_munich_mos179", "kit_munich_munichstreet02_mos90")
#: The table target whose words the packaged model serves.
CAR_TARGET = "car"
ATTRIBUTION = "KIT AIS Data Set, CC-BY 3.0"


def is_car_word(word: str) -> bool:
    """True when the offline label table maps ``word`` to ``car`` (alias, plural, article)."""
    from lmpath.labels.table import load_table

    return bool(word.strip()) and load_table().lookup(word) == CAR_TARGET


def packaged_model_for(word: str) -> Path:
    """The packaged context model for target ``word``.

    Raises
    ------
    SegmentationError
        ``word`` is not a car word (the model was fitted on cars only), or the file is missing.
    """
    if not is_car_word(word):
        raise SegmentationError(
            f"the packaged context model is for cars only (fitted on the KIT AIS car crops), "
            f"not for target {word!r}: give a model file ([prior] model: --model for lmpath "
            f"prior, --segmenter-model for lmpath plan); train one with "
            f"`python bench/train_context.py --out MODEL.npz`"
        )
    if not CAR_MODEL.is_file():
        raise SegmentationError(f"the packaged context model {CAR_MODEL} is missing")
    return CAR_MODEL


def model_record(path: str | Path) -> dict[str, Any]:
    """What ``summary.json`` records of a model file: its path, sha256 and whether it is packaged."""
    p = Path(path)
    try:
        digest = hashlib.sha256(p.read_bytes()).hexdigest()
    except OSError as exc:
        raise SegmentationError(f"cannot read model file: {exc}", path=p) from None
    rec: dict[str, Any] = {"file": str(p), "sha256": digest}
    packaged = p.resolve() == CAR_MODEL
    rec["packaged"] = packaged
    if packaged:
        rec["trained_on"] = list(CAR_SCENES)
        rec["attribution"] = ATTRIBUTION
    return rec
