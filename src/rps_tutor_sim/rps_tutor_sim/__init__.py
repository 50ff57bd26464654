"""Simulated tutor, the rules of the game and the offline experiment harness."""
