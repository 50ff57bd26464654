"""Test images drawn by hand: a plain canvas and a hand silhouette with a number of fingers."""

import cv2
import numpy as np
from rps_tutor_sim.hand_renderer import SKIN_TONES

BLUE = (40, 60, 200)


def canvas(colour=BLUE, shape=(240, 320)):
    img = np.zeros((*shape, 3), np.uint8)
    img[:] = colour
    return img


def draw_hand_shape(fingers: int) -> np.ndarray:
    """A synthetic skin silhouette: palm disc, forearm to the bottom edge, ``fingers`` fingers."""
    img = canvas()
    skin = tuple(int(v) for v in SKIN_TONES[2])
    cv2.circle(img, (160, 130), 30, skin, -1)
    cv2.rectangle(img, (140, 130), (180, 239), skin, -1)
    for k in range(fingers):
        ang = np.radians(-40 + 80 * (k + 0.5) / max(fingers, 1)) if fingers > 1 else 0.0
        tip = (int(160 + 85 * np.sin(ang)), int(130 - 85 * np.cos(ang)))
        cv2.line(img, (160, 130), tip, skin, 10)
    return img
