"""``ros2 run rps_motion speech``: the robot's voice, ``/iSpeak`` spoken through espeak-ng.

``-p mute:=true`` listens and says nothing.  Without espeak-ng installed it warns once and goes
on silent (the session does not need the voice).  ``-p wav_dir:=DIR`` writes each sentence to a
WAV there instead of the sound card.  Bad messages (not text) are dropped and counted.
"""

from __future__ import annotations

import sys
from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rps_common.node_health import InputHealth
from rps_common.node_main import spin_node
from rps_common.ros_params import declare
from std_msgs.msg import String

from rps_common import topics
from rps_motion.speech import ESPEAK, VOICE, WORDS_PER_MINUTE, Speaker, find_espeak


class SpeechNode(Node):
    """Sentences in, speech out."""

    def __init__(self, **kwargs) -> None:
        super().__init__("speech", **kwargs)
        self.mute = declare(self, "mute", False, "true: hear /iSpeak and say nothing")
        command = declare(self, "command", ESPEAK, "the espeak-ng executable")
        voice = declare(self, "voice", VOICE, "espeak-ng voice")
        wpm = declare(self, "words_per_minute", WORDS_PER_MINUTE, "speaking rate", lo=80, hi=450)
        wav_dir = declare(self, "wav_dir", "", "write each sentence to a WAV in this folder instead of speaking it")
        self.speaker = Speaker(command, voice, wpm, Path(wav_dir) if wav_dir else None)
        self.health = InputHealth(self, "rps_motion/speech", "speech")
        self.counts = self.health.counts
        self.silent = self.mute
        if not self.mute and find_espeak(command) is None:
            self.get_logger().warning(f"{command} is not installed (Debian: apt-get install espeak-ng): "
                                      "the robot stays silent")  # fmt: skip
            self.silent = True
        diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, topics.qos_profile(topics.DIAGNOSTICS))
        self.create_timer(2.0, lambda: diag.publish(self.health.diagnostics()))
        self.create_subscription(String, topics.SPEECH, self.on_sentence, topics.qos_profile(topics.SPEECH))

    def on_sentence(self, msg: String) -> None:
        text = msg.data if isinstance(msg.data, str) else ""
        if not text.strip():
            self.health.reject("empty_sentence", "ignored an empty /iSpeak sentence")
            return
        self.counts["heard"] += 1
        if self.silent:
            return
        problem = self.speaker.failed()
        if problem:
            self.get_logger().warning(f"espeak-ng failed ({problem}): the robot stays silent")
            self.silent = True
            return
        try:
            self.speaker.say(text)
            self.counts["spoken"] += 1
        except OSError as exc:
            self.get_logger().warning(f"cannot run espeak-ng ({exc}): the robot stays silent")
            self.silent = True

    def destroy_node(self) -> None:
        self.speaker.stop()
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_motion speech``."""
    return spin_node(SpeechNode, args, "speech")


if __name__ == "__main__":
    sys.exit(main())
