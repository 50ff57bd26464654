"""Damaged files for the defensive-reading tests: hypothesis strategies that truncate, flip bits in,
insert bytes into, empty or replace a good file's bytes."""

from __future__ import annotations

from hypothesis import strategies as st

WRONG_FORMATS = (b"", b"hello, this is a text file\n", b"\x89PNG\r\n\x1a\n" + bytes(64), b"PK\x03\x04" + bytes(40))


@st.composite
def damaged(draw, good: bytes) -> bytes:
    """``good`` damaged one way: truncated, bits flipped, bytes inserted, or another format."""
    kind = draw(st.sampled_from(["truncate", "flip", "insert", "wrong"]))
    n = len(good)
    if kind == "truncate":
        return good[: draw(st.integers(0, n - 1))]
    if kind == "flip":
        data = bytearray(good)
        for _ in range(draw(st.integers(1, 8))):
            data[draw(st.integers(0, n - 1))] ^= 1 << draw(st.integers(0, 7))
        return bytes(data)
    if kind == "insert":
        at = draw(st.integers(0, n))
        return good[:at] + draw(st.binary(min_size=1, max_size=4096)) + good[at:]
    return draw(st.sampled_from(WRONG_FORMATS))
