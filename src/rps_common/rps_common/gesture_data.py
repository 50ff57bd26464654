"""The layout of a gesture data set, shared by ``rps-render-hands`` (which writes one) and
``rps-train-elm`` / ``rps-eval-gestures`` (which read one):

    DIR/<class>/<name>.<ext>        an image showing <class>
    DIR/masks/<class>/<name>.png    optional: that image's hand pixels (255), same size
"""

from __future__ import annotations

from pathlib import Path

from rps_common.vocabulary import Move

HAND_CLASSES = tuple(m.word for m in Move)  # a hand showing a move: rock, paper, scissors
NONE = "none"  # no hand, or a hand that shows no move
CLASSES = (*HAND_CLASSES, NONE)  # every gesture class, in this order: the class folders, the ELM outputs
MASKS_DIR = "masks"


def mask_path(image: str | Path, label: str) -> Path:
    """Where the hand mask of ``image`` (in ``DIR/<label>/``) is, or would be."""
    image = Path(image)
    return image.parent.parent / MASKS_DIR / label / (image.stem + ".png")
