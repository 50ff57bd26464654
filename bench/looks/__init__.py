"""What the skin front end's looks add and cost, and what limits its answers: research code of
bench/look_replay.py and bench/look_bounds.py (no user command needs it)."""
