"""The robot's voice: what ``/iSpeak`` says, spoken by espeak-ng (no ROS).

The iCub says "one", "two", "three", "go", then its answer ("I win", "you win", "no one wins").
Each sentence is one espeak-ng process; a sentence that arrives while the last is still being
said cuts it short, so that the count keeps time with the arm (WORD_GAP is 0.5 s).
"""

from __future__ import annotations

import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

ESPEAK = "espeak-ng"  # Debian's espeak-ng package
VOICE = "en"
WORDS_PER_MINUTE = 190  # espeak-ng's 175 is slow for the count: "three" would run into "go"
MAX_TEXT = 200  # characters: a sentence longer than this is not the robot's (bad input is cut)


def find_espeak(command: str = ESPEAK) -> str | None:
    """The path of espeak-ng, or None when it is not installed."""
    return shutil.which(command)


def espeak_argv(text: str, wav: Path | None = None, voice: str = VOICE, wpm: int = WORDS_PER_MINUTE,
                command: str = ESPEAK) -> list[str]:  # fmt: skip
    """The espeak-ng command line that says ``text`` (to the sound card, or into ``wav``)."""
    argv = [command, "-v", voice, "-s", str(int(wpm))]
    if wav is not None:
        argv += ["-w", str(wav)]
    return [*argv, "--", clean(text)]


def clean(text: str) -> str:
    """What of a sentence is spoken: printable, one line, at most MAX_TEXT characters."""
    return " ".join("".join(c if c.isprintable() else " " for c in str(text)).split())[:MAX_TEXT]


@dataclass
class Speaker:
    """Says one sentence at a time with espeak-ng; ``wav_dir``: write each to a numbered WAV there
    instead (a record of what was said, and how the tests hear it)."""

    command: str = ESPEAK
    voice: str = VOICE
    wpm: int = WORDS_PER_MINUTE
    wav_dir: Path | None = None

    def __post_init__(self) -> None:
        self._current: subprocess.Popen | None = None
        self.spoken = 0
        self.cut_short = 0

    def say(self, text: str) -> Path | None:
        """Start saying ``text``, cutting short a sentence still being said; the WAV's path when
        writing to ``wav_dir``.  OSError when espeak-ng cannot be started."""
        words = clean(text)
        if not words:
            return None
        if self._current is not None and self._current.poll() is None:
            self._current.terminate()
            self.cut_short += 1
        wav = None
        if self.wav_dir is not None:
            self.wav_dir.mkdir(parents=True, exist_ok=True)
            wav = self.wav_dir / f"{self.spoken:05d}.wav"
        argv = espeak_argv(words, wav, self.voice, self.wpm, self.command)
        self._current = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        self.spoken += 1
        return wav

    def wait(self, timeout: float = 10.0) -> int | None:
        """Wait for the sentence being said; its exit code (None: nothing said yet)."""
        return None if self._current is None else self._current.wait(timeout)

    def failed(self) -> str | None:
        """espeak-ng's complaint when the last sentence ended with an error, else None."""
        if self._current is None or self._current.poll() in (None, 0) or self._current.returncode < 0:
            return None
        err = self._current.stderr.read().decode(errors="replace").strip() if self._current.stderr else ""
        return err.splitlines()[-1] if err else f"exit {self._current.returncode}"

    def stop(self) -> None:
        """Cut short whatever is being said."""
        if self._current is not None and self._current.poll() is None:
            self._current.terminate()
