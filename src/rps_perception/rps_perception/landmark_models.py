"""MediaPipe's palm detector and hand landmark model, as shipped TFLite files run by LiteRT.

The two files are MediaPipe 0.10.21's ``palm_detection_lite.tflite`` and
``hand_landmark_lite.tflite`` (Apache-2.0, ``models/MEDIAPIPE_LICENSE``), copied unchanged from
that release's wheel; ``models/MEDIAPIPE_MODELS.json`` records their SHA-256.  They are shipped
in the package rather than extracted from the wheel at set-up so that a stock Jazzy
``colcon build`` and an offline machine have them too, and the runtime needs no ``mediapipe``.
The lite pair is chosen over the full one for speed: on this 2-core machine with one thread the
palm detector takes 11 ms (full: 14) and the landmark model 5 ms (full: 11), which keeps a photo
under 20 ms and a tracked video frame under 10 (docs/perception.md).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

PALM_MODEL = "palm_detection_lite.tflite"
LANDMARK_MODEL = "hand_landmark_lite.tflite"
MANIFEST = "MEDIAPIPE_MODELS.json"
INFERENCE_THREADS = 1  # one core per model: the other runs the rest of the graph (the learner, ROS)


class LandmarkModelError(ValueError):
    """A hand model file that is missing, changed or unreadable; the message names it."""


def models_dir() -> Path:
    """The folder of the models shipped inside the package."""
    return Path(str(resources.files("rps_perception") / "models"))


def expected_sha256(name: str) -> str:
    """The SHA-256 the manifest records for the shipped model file ``name``."""
    manifest = json.loads((models_dir() / MANIFEST).read_text())
    return manifest["files"][name]["sha256"]


def check_model_file(path: Path, sha256: str) -> Path:
    """``path`` if it exists and hashes to ``sha256``; otherwise LandmarkModelError naming both."""
    if not path.is_file():
        raise LandmarkModelError(f"hand model file {path} is missing (expected SHA-256 {sha256})")
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    if digest != sha256:
        raise LandmarkModelError(
            f"hand model file {path} has SHA-256 {digest}, expected {sha256} (changed or damaged)"
        )
    return path


@dataclass
class TfliteModel:
    """One TFLite model loaded into a LiteRT interpreter (XNNPACK, INFERENCE_THREADS)."""

    path: Path
    interpreter: object
    input_index: int
    input_shape: tuple[int, ...]
    outputs: dict[str, int]  # output tensor name (Identity, Identity_1, ...) -> index

    @classmethod
    def load(cls, path: Path, sha256: str | None = None) -> TfliteModel:
        """Load ``path``, first checking its hash when ``sha256`` is given."""
        if sha256 is not None:
            check_model_file(path, sha256)
        try:
            from ai_edge_litert.interpreter import Interpreter
        except ImportError as exc:  # pragma: no cover - a broken install
            raise LandmarkModelError(
                "the landmark front end needs LiteRT: pip install ai-edge-litert (requirements.txt)"
            ) from exc
        try:
            interpreter = Interpreter(model_path=str(path), num_threads=INFERENCE_THREADS)
            interpreter.allocate_tensors()
        except (ValueError, RuntimeError) as exc:
            raise LandmarkModelError(f"hand model file {path} cannot be loaded: {exc}") from None
        inp = interpreter.get_input_details()[0]
        outputs = {d["name"]: d["index"] for d in interpreter.get_output_details()}
        return cls(path, interpreter, inp["index"], tuple(int(v) for v in inp["shape"]), outputs)

    def __call__(self, tensor: np.ndarray) -> dict[str, np.ndarray]:
        """Run the model on one (1, H, W, 3) float32 tensor; its outputs by tensor name."""
        self.interpreter.set_tensor(self.input_index, tensor)
        self.interpreter.invoke()
        return {name: self.interpreter.get_tensor(i) for name, i in self.outputs.items()}


def load_shipped(name: str) -> TfliteModel:
    """The shipped model ``name`` (PALM_MODEL or LANDMARK_MODEL), checked against its hash."""
    return TfliteModel.load(models_dir() / name, expected_sha256(name))
