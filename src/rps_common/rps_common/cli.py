"""Command lines that refuse bad arguments up front: one line on stderr, exit code 2.

Every ``rps-*`` command builds its parser with :class:`Parser` and types its numbers with
:func:`number` or :func:`integer` (finite, in a range) and its output folders with
:func:`out_dir` (writable, checked without writing anything), so that nothing is computed or
written before every argument is known to be good.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn

from rps_common.files import nearest_existing

USAGE_ERROR = 2  # argparse's, and the shell's, exit code of a usage error


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are one line, ``PROG: MESSAGE``, and exit 2."""

    def error(self, message: str) -> NoReturn:
        """Print ``PROG: MESSAGE`` (no usage block) and exit 2."""
        self.exit(USAGE_ERROR, f"{self.prog}: {message} (see --help)\n")


def fail(prog: str, message: str) -> NoReturn:
    """A bad argument found after parsing (a file's content, two options together): one line, exit 2.
    A message of several lines (a YAML parser's) is joined into one."""
    print(f"{prog}: {' '.join(message.split())}", file=sys.stderr)
    raise SystemExit(USAGE_ERROR)


def number(lo: float = -math.inf, hi: float = math.inf, *, lo_open: bool = False) -> Callable[[str], float]:
    """An argparse type: a finite float in [lo, hi] (or (lo, hi] with ``lo_open``)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        low_ok = value > lo if lo_open else value >= lo
        if not (math.isfinite(value) and low_ok and value <= hi):
            raise argparse.ArgumentTypeError(f"{text} must be in {'(' if lo_open else '['}{lo:g}, {hi:g}]")
        return value

    parse.__name__ = "number"  # argparse names the type in its messages
    parse.lo, parse.hi, parse.lo_open = lo, hi, lo_open  # type: ignore[attr-defined]
    return parse


def integer(lo: int, hi: int) -> Callable[[str], int]:
    """An argparse type: an int in [lo, hi]."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{text} must be in [{lo}, {hi}]")
        return value

    parse.__name__ = "integer"
    parse.lo, parse.hi = lo, hi  # type: ignore[attr-defined]
    return parse


def writable_folder_problem(path: Path) -> str | None:
    """Why files cannot be made in folder ``path`` (made if missing), or None if they can.  Only
    a temporary file in its nearest existing ancestor is made, and removed at once."""
    probe = nearest_existing(path)
    if not probe.is_dir():
        return f"{probe} is a file, not a folder"
    try:
        with tempfile.TemporaryFile(dir=probe):
            pass
    except OSError as exc:
        return f"cannot write in {probe} ({exc.strerror or exc})"
    return None


def out_dir(text: str) -> Path:
    """An argparse type: a folder that can be written (it need not exist yet)."""
    path = Path(text)
    problem = writable_folder_problem(path)
    if problem:
        raise argparse.ArgumentTypeError(f"{text}: {problem}")
    return path


def out_file(text: str) -> Path:
    """An argparse type: a file that can be written (its folder need not exist yet)."""
    path = Path(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text} is a folder, not a file")
    problem = writable_folder_problem(path.parent)
    if problem:
        raise argparse.ArgumentTypeError(f"{text}: {problem}")
    return path


def existing(text: str) -> Path:
    """An argparse type: a file or folder that exists."""
    path = Path(text)
    if not path.exists():
        raise argparse.ArgumentTypeError(f"{text}: no such file or folder")
    return path
