"""Perception of the rps robot loop: the tutor's hand (skin filter + ELM) and the forearm skin."""
