"""MediaPipe Hands + a finger-counting rule, the peer of bench/gesture_speed.py.

Runs in bench/peers/.venv-mediapipe (numpy < 2).  Reads frames (N, 240, 320, 3) uint8 rgb from
an .npy file, prints JSON: {"labels": [...], "ms_per_frame": ...}.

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


def classify(landmarks) -> str:
    pts = np.array([(p.x, p.y) for p in landmarks.landmark])
    wrist = pts[0]
    ext = [np.linalg.norm(pts[t] - wrist) > 1.1 * np.linalg.norm(pts[p] - wrist) for t, p in FINGERS]
    n = sum(ext)
    if n >= 3:
        return "paper"
    if n == 2:
        return "scissors"
    return "rock"


def main() -> int:
    frames = np.load(sys.argv[1])
    labels = []
    with mp.solutions.hands.Hands(static_image_mode=True, max_num_hands=1, min_detection_confidence=0.5) as hands:
        hands.process(frames[0])  # warm-up (graph start)
        t0 = time.perf_counter()
        for f in frames:
            res = hands.process(np.ascontiguousarray(f))
            labels.append(classify(res.multi_hand_landmarks[0]) if res.multi_hand_landmarks else "none")
        ms = (time.perf_counter() - t0) * 1000 / len(frames)
    print(json.dumps({"labels": labels, "ms_per_frame": ms}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
