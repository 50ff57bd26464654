"""Shared vocabulary of the rps robot loop (no rules of the game live here)."""
