"""MediaPipe Hands (legacy solution) + a finger-counting rule, the peer of the gesture benchmarks.

Runs in bench/peers/.venv-mediapipe (numpy < 2).  Reads frames (N, H, W, 3) uint8 rgb from an
.npy file and prints JSON: {"labels": [...], "ms_per_frame": ..., "landmarks": [...]}, where each
landmarks entry is the 21 (x, y) points in pixels of the hand read, or null.  ``--video``: the
frames are a video, read in order with the solution's tracking (static_image_mode off);
otherwise each frame is a photo on its own.  model_complexity 1 (the full models, the solution's
default), max_num_hands 1, confidences 0.5.

Rule: a finger (index, middle, ring, pinky) is extended when its tip is farther from the wrist
than its PIP joint by 10 %; 3 or 4 extended -> paper, 2 -> scissors, 0 or 1 -> rock; no hand
detected -> none.  (The thumb is left out: its tip-to-wrist distance barely changes between a
fist and an open hand seen from the front.)
"""

import json
import sys
import time

import mediapipe as mp
import numpy as np

FINGERS = [(8, 6), (12, 10), (16, 14), (20, 18)]  # (tip, pip) landmark indices


def classify(pts: np.ndarray) -> str:
    wrist = pts[0]
    n = sum(np.linalg.norm(pts[t] - wrist) > 1.1 * np.linalg.norm(pts[p] - wrist) for t, p in FINGERS)
    if n >= 3:
        return "paper"
    if n == 2:
        return "scissors"
    return "rock"


def main() -> int:
    frames = np.load(sys.argv[1])
    video = "--video" in sys.argv[2:]
    labels, points = [], []
    h, w = frames.shape[1:3]
    with mp.solutions.hands.Hands(static_image_mode=not video, max_num_hands=1, min_detection_confidence=0.5,
                                  min_tracking_confidence=0.5) as hands:
        with mp.solutions.hands.Hands(static_image_mode=True, max_num_hands=1) as warm:
            warm.process(frames[0])  # the graph's first run, outside the timing
        hands.process(frames[0])
        t0 = time.perf_counter()
        for f in frames:
            res = hands.process(np.ascontiguousarray(f))
            if res.multi_hand_landmarks:
                pts = np.array([(p.x * w, p.y * h) for p in res.multi_hand_landmarks[0].landmark])
                labels.append(classify(pts))
                points.append(pts.round(2).tolist())
            else:
                labels.append("none")
                points.append(None)
        ms = (time.perf_counter() - t0) * 1000 / len(frames)
    print(json.dumps({"labels": labels, "ms_per_frame": ms, "landmarks": points}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
