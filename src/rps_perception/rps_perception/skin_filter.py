"""The skin-colour filter (paper section II.D) and the clean-up of its mask.

Skin is a box in the YCrCb chroma plane that holds for very light to very dark skin alike
(chroma does not depend much on melanin, luminance does), plus a floor on luminance so that
near-black pixels, whose chroma is noise, are not taken for skin.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np


@dataclass(frozen=True)
class SkinFilterParams:
    """Bounds of skin in YCrCb (OpenCV's 8-bit scaling) and the clean-up sizes."""

    cr_min: int = 133  # Chai & Ngan (1999) give Cr 133-173, Cb 77-127, a box that is widely used
    cr_max: int = 180  #   and holds across skin tones; Cr is widened to 180 for reddened and
    cb_min: int = 70  #   warm-lit skin, Cb to 70 for dark skin under warm light
    cb_max: int = 130  #   (docs/skin_constants.md)
    y_min: int = 20  # luminance floor: below it chroma is camera noise (very dark skin in dim light
    #   sits at Y 20-30, so the floor is low)
    open_px: int = 0  # opening (px; 0 = none) removes speckles (camera noise, textured backgrounds),
    close_px: int = 0  #   closing fills nail highlights and creases.  The classifier's half-resolution
    #   frame is area-averaged, which does both already (docs/skin_constants.md); on a full-resolution
    #   frame use 3 and 3 (5 merges fingers held a few px apart)

    def validate(self) -> None:
        """Raise ``ValueError`` naming a bound that is out of range."""
        for name in ("cr_min", "cr_max", "cb_min", "cb_max", "y_min"):
            if not 0 <= getattr(self, name) <= 255:
                raise ValueError(f"skin filter {name}={getattr(self, name)} must be in 0..255")
        if self.cr_min > self.cr_max or self.cb_min > self.cb_max:
            raise ValueError("skin filter bounds: need cr_min <= cr_max and cb_min <= cb_max")
        if self.open_px < 0 or self.close_px < 0:
            raise ValueError("skin filter open_px and close_px must be >= 0 (0: no opening or closing)")


DEFAULT_SKIN_FILTER = SkinFilterParams()
# The classifier's second and third looks at a frame in which the default box finds no hand
# (classifier.RETRY_SKIN_FILTERS): each was the best box to add, in that order (docs/skin_constants.md).
WIDE_SKIN_FILTER = SkinFilterParams(cr_min=126, cr_max=190, cb_max=135)  # very light skin under a
#   cool white balance or overexposed keeps only a little chroma (Cr 126-133), and skin under
#   warm light goes over Cr 180: the default box takes a hand like that only in pieces
NARROW_SKIN_FILTER = SkinFilterParams(cr_min=138, cb_max=125)  # a hand in front of a skin-coloured
#   wall, wood or a face of the same tone merges with it in the default box; a box that drops
#   the wall's paler or yellower shades leaves the hand as a region of its own


def skin_mask(rgb: np.ndarray, params: SkinFilterParams = DEFAULT_SKIN_FILTER) -> np.ndarray:
    """Raw skin mask of an (H, W, 3) uint8 rgb image: uint8, 255 = skin."""
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"skin_mask needs an (H, W, 3) uint8 rgb image, got {rgb.shape} {rgb.dtype}")
    return box_mask(cv2.cvtColor(rgb, cv2.COLOR_RGB2YCrCb), params)


def box_mask(ycrcb: np.ndarray, params: SkinFilterParams = DEFAULT_SKIN_FILTER) -> np.ndarray:
    """Raw skin mask of an image already in YCrCb (OpenCV's 8-bit scaling): uint8, 255 = skin.
    One conversion then serves several boxes."""
    lo = np.array([params.y_min, params.cr_min, params.cb_min], np.uint8)
    hi = np.array([255, params.cr_max, params.cb_max], np.uint8)
    return cv2.inRange(ycrcb, lo, hi)


@lru_cache(maxsize=8)
def _kernel(size: int) -> np.ndarray:  # made once per size (read-only to OpenCV)
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))


def clean_mask(mask: np.ndarray, params: SkinFilterParams = DEFAULT_SKIN_FILTER) -> np.ndarray:
    """Opening then closing of a skin mask (uint8 0/255); a size of 0 skips that step."""
    out = mask
    if params.open_px > 0:
        out = cv2.morphologyEx(out, cv2.MORPH_OPEN, _kernel(params.open_px))
    if params.close_px > 0:
        out = cv2.morphologyEx(out, cv2.MORPH_CLOSE, _kernel(params.close_px))
    return out


def filtered_mask(rgb: np.ndarray, params: SkinFilterParams = DEFAULT_SKIN_FILTER) -> np.ndarray:
    """Skin mask after clean-up: what the hand finder works on."""
    return clean_mask(skin_mask(rgb, params), params)
