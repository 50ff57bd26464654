"""The robot side of the game: speech, arm and hand motion, face (iCub right arm)."""
