"""Whether one reader of a set of frames is better than another (no rclpy).

Two models or settings read the same frames; the frames both read right or both wrong say nothing
about which is better, only those just one of them reads right do.  McNemar's exact test asks how
likely a split of those frames at least this uneven would be if neither were better (a binomial
test at one half).  On 2000 rendered frames of which each reader misreads about 60, differences of
a few frames are usually chance: 7 frames gained against 3 lost has p = 0.34, 10 against 2 has
p = 0.04.
"""

from __future__ import annotations

import scipy.stats


def paired_p_value(gains: int, losses: int) -> float:
    """McNemar's exact two-sided p-value for ``gains`` frames only one reader reads right against
    ``losses`` only the other does (1.0 when they agree on every frame)."""
    if gains < 0 or losses < 0:
        raise ValueError(f"frame counts must be >= 0, got {gains} and {losses}")
    n = gains + losses
    if n == 0:
        return 1.0
    return float(scipy.stats.binomtest(gains, n, 0.5).pvalue)
