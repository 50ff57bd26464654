"""The gesture classifier: skin filter -> hand candidates -> features -> ELM.

Every candidate region is scored by the ELM over rock, paper, scissors and none; the frame's
answer is the candidate whose best hand class beats its "none" score by the widest margin, if
that margin is above ``MIN_MARGIN``, or "none" when no candidate's is (a face, a wall, a bare
arm, or no skin at all).  A candidate with another palm (``Candidate.other_palm``: a region
leaving the image, whose palm was moved off its widest point) that is not a clear hand already
is scored about that palm too, as one more row (screened like any other): whichever reads as the
clearer hand can be the answer.  A frame without a hand is looked at again through wider and
narrower skin boxes, then as the graph segments of its skin mask, cut along colour edges, then,
if it is dark, brightened, and last, if its colours are cast, white-balanced.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path

import cv2
import numpy as np
from numba import njit
from rps_common.gesture_data import HAND_CLASSES, NONE
from threadpoolctl import threadpool_limits

from rps_perception import features, hand_finder, hidden_layer
from rps_perception.committee import ELMCommittee, GestureModel, load_model
from rps_perception.elm import ModelFileError
from rps_perception.features import (
    N_FEATURES,
    N_SHAPE_FEATURES,
    appearance_features,
    candidate_features,
    shape_features,
)
from rps_perception.hand_finder import (
    SPLIT_MIN_AREA,
    Candidate,
    Region,
    colour_part_candidates,
    region_candidates,
    segment_regions,
    skin_regions,
)
from rps_perception.skin_filter import (
    DEFAULT_SKIN_FILTER,
    NARROW_SKIN_FILTER,
    WIDE_SKIN_FILTER,
    SkinFilterParams,
    box_mask,
    clean_mask,
    filtered_mask,
)

DEFAULT_MODEL = "gesture_elm.npz"
MIN_AREA = 250  # camera px: smaller skin regions are specks (the smallest rendered hand is ~1400 px)
MIN_PALM_RADIUS = 8.0  # camera px: narrower regions are not hands (the smallest rendered palm is 9.3)
WORK_SCALE = 0.5  # regions are found and described at half the camera's resolution (speed)
MIN_MARGIN = 0.1  # a candidate is a hand when its best hand score beats its none score by more than
#   this: it keeps ~98 % of frames without a hand none, since a false hand is a move not made
#   (docs/skin_constants.md; re-check after a retrain with bench/thresholds.py)
SPLIT_SKIP_MARGIN = 1.0  # a region that is a hand by this margin is not split by colour (no loss,
#   a third of frames skip the split; docs/skin_constants.md)
SHAPE_SCREEN_MARGIN = -1.0  # a candidate whose shape member alone puts "none" ahead of every hand
#   by more than 1.0 is not described further: faces, walls and arms screened at no cost in
#   accuracy, HOG spared for over half the candidates (docs/skin_constants.md)
OTHER_PALM_SKIP_MARGIN = 1.5  # a candidate that is a hand by more than this is not read about its
#   other palm (Candidate.other_palm): it is clear about its own (docs/skin_constants.md)


def other_palm_wanted(margins: np.ndarray) -> np.ndarray:
    """Which candidates are read about their other palm too, from their hand margins: those not
    already clear hands (OTHER_PALM_SKIP_MARGIN)."""
    return margins <= OTHER_PALM_SKIP_MARGIN


def rows_read(alt_of: np.ndarray, margins: np.ndarray) -> np.ndarray:
    """Which rows of a frame's candidates and their other palms (``alt_of``, as
    :func:`frame_candidates` gives it; ``margins``, every row's hand margin) classify reads: each
    candidate's own palm, and the other palm of each that was not a clear hand already."""
    return (alt_of < 0) | other_palm_wanted(margins)[np.maximum(alt_of, 0)]


RETRY_SKIN_FILTERS = (WIDE_SKIN_FILTER, NARROW_SKIN_FILTER)  # a frame in which the default box finds
#   no hand is looked at through these in turn; the first hand by more than RETRY_MIN_MARGIN is the
#   answer (skin_filter.py says what each box is for; docs/skin_constants.md)
RETRY_MIN_MARGIN = 0.4  # every retry look is another chance of a false hand (docs/skin_constants.md)


SEGMENT_SKIN_FILTER = DEFAULT_SKIN_FILTER  # the last look cuts the large regions of this box's mask
#   into graph segments along colour edges (hand_finder.segment_regions), so that a hand merged with
#   a wall, face or forearm comes apart from it; made only when no other look found a hand
SEGMENT_MAX_REGIONS = 5  # the largest graph segments of that look become candidates (docs/skin_constants.md)


DARK_LOOK = True  # a dark frame without a hand (gain to DARK_LUMA over DARK_MIN_GAIN) is looked at
#   brightened, through the skin box, then as graph segments: dim light pulls skin's chroma toward
#   grey, out of every box, and a gain pushes it back.  Brightened at full resolution, then halved
#   (brightening the half frame amplifies its rounding).  The renderer's dark frames keep their
#   skin colours, so only real photos show the gain (docs/skin_constants.md)
DARK_LUMA = 110.0  # the mean grey level a dark frame is brightened to (the median rendered frame's: 107)
DARK_MIN_GAIN = 1.3  # frames whose gain to DARK_LUMA is at most this (mean grey level 85 or more) are not dark
DARK_MAX_GAIN = 3.0  # the gain is capped here: a nearly black frame is mostly noise brightened

BALANCE_LOOK = True  # a frame without a hand whose colours are cast (CAST_MIN) is looked at once more
#   through the skin box with its white balanced (grey world; brightened too when it is dark and
#   the dark look is on): a cast moves skin out of the boxes (docs/skin_constants.md)
CAST_MIN = 0.08  # a frame is cast when a channel's grey-world gain is off 1 by more than this (log
#   units; rendered frames: median 0.22, the real photos 0.06-0.24)


def cast_gains(rgb: np.ndarray) -> np.ndarray | None:
    """The grey-world gains (R, G, B) of a frame whose colours are cast by more than CAST_MIN, else
    None."""
    means = np.array(cv2.mean(rgb)[:3]) + 1e-3
    gains = means.mean() / means
    return gains if float(np.abs(np.log(gains)).max()) > CAST_MIN else None


def dark_gain(grey: np.ndarray) -> float:
    """The gain that brings a frame of mean grey level under DARK_LUMA / DARK_MIN_GAIN up to
    DARK_LUMA (at most DARK_MAX_GAIN), or 0 for a frame that is not dark."""
    gain = min(DARK_MAX_GAIN, DARK_LUMA / max(float(np.mean(grey)), 1.0))
    return gain if gain > DARK_MIN_GAIN else 0.0


RELOOK_MARGIN = 0.0  # a first-look hand by a margin under this is looked at through the retry boxes
#   too, and the clearest hand over all looks is the answer; 0 or less: never.  An option of
#   accuracy for speed (docs/skin_constants.md)

PART_RELOOK_MARGIN = 1.0  # the same for a first-look hand that is a colour-split part (the first
#   look's guess at a merged hand; later looks often cut it out whole).  It never turns a frame's
#   none into a hand (docs/skin_constants.md)


@njit(cache=True, nogil=True)
def _hand_margins(scores: np.ndarray, hand: np.ndarray, none: int) -> tuple[np.ndarray, np.ndarray]:
    """For each row of ``scores``: the column among ``hand`` with the highest score (the first on
    a tie) and that score minus the score in column ``none`` (minus 0 when ``none`` < 0).  One
    compiled pass: the classifier asks this of every look's candidates several times, and
    numpy's five calls for it cost 9 us (this, 1 us)."""
    n = scores.shape[0]
    cls = np.empty(n, np.int64)
    margin = np.empty(n, scores.dtype)
    for i in range(n):
        best = hand[0]
        for c in hand[1:]:
            if scores[i, c] > scores[i, best]:
                best = c
        cls[i] = best
        margin[i] = scores[i, best] - scores[i, none] if none >= 0 else scores[i, best]
    return cls, margin


FRAME_BLAS_THREADS = 1  # numpy's BLAS threads in a process that classifies frames: a frame's products
#   are a few rows by 2500 units, too small to share out, and the loop's other nodes keep the
#   second core (docs/skin_constants.md).  Training keeps every thread: its Gram matrices gain


def limit_blas_threads(threads: int = FRAME_BLAS_THREADS) -> threadpool_limits:
    """Run numpy's BLAS in this process on ``threads`` threads (FRAME_BLAS_THREADS) from now on,
    or within ``with limit_blas_threads():`` only (the limit is lifted on leaving it).  For
    processes that classify frames, not for training."""
    return threadpool_limits(limits=threads, user_api="blas")


def default_model_path() -> Path:
    """The model shipped inside the package (trained on rendered scenes)."""
    return Path(str(resources.files("rps_perception") / "models" / DEFAULT_MODEL))


@dataclass
class GestureResult:
    """What one frame shows."""

    label: str  # rock / paper / scissors / none
    margin: float  # best hand score minus the none score of the chosen candidate (<= min_margin: none)
    box: tuple[int, int, int, int] | None = None  # (x, y, w, h) of the chosen candidate
    scores: dict[str, float] = field(default_factory=dict)
    part: bool = False  # the hand's candidate (where ``box`` is) is a colour-split part of a region


@dataclass
class FrameRegions:
    """A frame at half resolution (WORK_SCALE) and its skin regions, before any is described."""

    small: np.ndarray  # (h, w, 3) uint8 rgb at half resolution
    regions: list[Region]
    min_area: int  # the smallest region or part kept, in half-resolution pixels
    _grey: np.ndarray | None = None
    split: bool = True  # large regions may be split by colour (not graph segments: already cut)
    name: str = ""  # which look of :meth:`GestureClassifier.looks` this is: "first", "retry 1" ..
    #   (one a retry box), "segments", "dark", "dark segments", "balance"

    @property
    def grey(self) -> np.ndarray:
        """The half-resolution frame in grey levels (made on first use)."""
        if self._grey is None:
            self._grey = cv2.cvtColor(self.small, cv2.COLOR_RGB2GRAY)
        return self._grey


@dataclass(frozen=True)
class ScoredLook:
    """The candidates one look scored (:meth:`GestureClassifier.scored_look`) and their rows."""

    candidates: list[Candidate]  # the regions (and the other palms read), then the colour parts
    scores: np.ndarray  # (n, classes) the committee's scores of each
    cls: np.ndarray  # (n,) the index of each one's best hand class
    margin: np.ndarray  # (n,) its best hand score minus its none score
    n_regions: int  # the rows before the colour parts


def frame_regions(rgb: np.ndarray, skin: SkinFilterParams = DEFAULT_SKIN_FILTER, max_candidates: int = 3,
                  min_area: int = MIN_AREA) -> FrameRegions:  # fmt: skip
    """A frame at half resolution, its skin mask and its largest skin regions.

    The skin filter runs on the half-resolution frame: each of its pixels is the mean of 2x2
    camera pixels, which removes the speckle and pinholes an opening and closing removed at full
    resolution, at a fifth of the cost.  (The mask made at full resolution, cleaned and then
    halved, gave 0.8815 / 0.8855 frame accuracy against 0.8855 / 0.8905 this way: two seeds of
    the random layers, 10000 training frames, 2000 of seed 2.)
    """
    return regions_of(half_frame(rgb), skin, max_candidates, min_area)


def half_frame(rgb: np.ndarray) -> np.ndarray:
    """The frame at WORK_SCALE, area-averaged."""
    h, w = rgb.shape[:2]
    size = (max(1, round(w * WORK_SCALE)), max(1, round(h * WORK_SCALE)))
    if (size[0] * 2, size[1] * 2) == (w, h):
        # exactly halved, OpenCV's exact bilinear resize takes the mean of each 2x2 block, rounded
        # as the area average rounds it: the same pixels (tested), in 53 us instead of 65 for a frame
        return cv2.resize(rgb, size, interpolation=cv2.INTER_LINEAR_EXACT)
    return cv2.resize(rgb, size, interpolation=cv2.INTER_AREA)


def regions_of(small: np.ndarray, skin: SkinFilterParams = DEFAULT_SKIN_FILTER, max_candidates: int = 3,
               min_area: int = MIN_AREA, grey: np.ndarray | None = None,
               ycrcb: np.ndarray | None = None) -> FrameRegions:  # fmt: skip
    """The largest skin regions of a frame already at WORK_SCALE (``min_area`` in camera px);
    ``grey`` and ``ycrcb``, the frame in grey levels and in YCrCb if made already."""
    min_small = _work_area(min_area)
    mask = filtered_mask(small, skin) if ycrcb is None else clean_mask(box_mask(ycrcb, skin), skin)
    return FrameRegions(small, skin_regions(mask, max_candidates, min_small), min_small, grey)


def _work_area(min_area: int) -> int:
    """An area in camera px as half-resolution (WORK_SCALE) px, at least 1."""
    return max(1, int(min_area * WORK_SCALE * WORK_SCALE))


def segment_look(small: np.ndarray, ycrcb: np.ndarray, grey: np.ndarray | None = None,
                 min_area: int = MIN_AREA) -> FrameRegions:  # fmt: skip
    """A frame already at WORK_SCALE (and in YCrCb) as the SEGMENT_MAX_REGIONS largest graph segments
    of its SEGMENT_SKIN_FILTER mask (hand_finder.segment_regions), not to be split by colour."""
    min_small = _work_area(min_area)
    mask = clean_mask(box_mask(ycrcb, SEGMENT_SKIN_FILTER), SEGMENT_SKIN_FILTER)
    regions = segment_regions(small, mask, SEGMENT_MAX_REGIONS, min_small)
    return FrameRegions(small, regions, min_small, grey, split=False)


def same_regions(a: FrameRegions, b: FrameRegions) -> bool:
    """Whether two skin masks of one frame gave the same regions (so the same candidates)."""
    return len(a.regions) == len(b.regions) and all(
        p.origin == q.origin and p.box_size == q.box_size and p.area == q.area and np.array_equal(p.mask, q.mask)
        for p, q in zip(a.regions, b.regions, strict=True)
    )


def _palm_sized(cands: list[Candidate]) -> list[Candidate]:
    return [c for c in cands if c.radius / c.scale / WORK_SCALE >= MIN_PALM_RADIUS]


def region_candidate_list(frame: FrameRegions) -> list[Candidate]:
    """The frame's skin regions as candidates (those with a palm large enough)."""
    return _palm_sized(region_candidates(frame.regions))


def part_candidate_list(frame: FrameRegions) -> list[Candidate]:
    """The colour-split parts of the frame's large regions as candidates."""
    return _palm_sized(colour_part_candidates(frame.regions, frame.small, frame.min_area))


def with_other_palms(cands: list[Candidate]) -> tuple[list[Candidate], np.ndarray]:
    """``cands`` followed by each one's other palm (those that have one), and for every row of
    the result the index of the candidate it is the other palm of (-1 for ``cands`` themselves)."""
    others = [(k, o) for k, c in enumerate(cands) if (o := c.other_palm()) is not None]
    alt_of = np.array([-1] * len(cands) + [k for k, _ in others], np.int64)
    return cands + [o for _, o in others], alt_of


def described_candidates(cands: list[Candidate], frame: FrameRegions) -> tuple[list[Candidate], np.ndarray]:
    """Candidates and their full feature rows (n, N_FEATURES), every one described (no screen)."""
    if not cands:
        return cands, np.zeros((0, N_FEATURES), np.float32)
    return cands, np.array([candidate_features(c, frame.grey) for c in cands], np.float32)


def frame_candidates(rgb: np.ndarray, skin: SkinFilterParams = DEFAULT_SKIN_FILTER, max_candidates: int = 3,
                     min_area: int = MIN_AREA) -> tuple[list[Candidate], np.ndarray, np.ndarray]:  # fmt: skip
    """Every candidate of a frame (its regions, then their colour parts, then the other palms of
    those that have one: :func:`with_other_palms`), their features (n, N_FEATURES) and which
    candidate each other palm belongs to (-1 for the candidates themselves); no model needed.
    This is what training sees.

    The skin mask is made, and regions are found and described, at half resolution
    (WORK_SCALE), which keeps a 24 px palm at 12 px, enough for every feature, at a quarter
    of the cost.  Candidate coordinates are in half-resolution pixels.
    """
    frame = frame_regions(rgb, skin, max_candidates, min_area)
    cands, alt_of = with_other_palms(region_candidate_list(frame) + part_candidate_list(frame))
    return cands, described_candidates(cands, frame)[1], alt_of


class GestureClassifier:
    """Frame in, gesture out.  ``model`` defaults to the shipped one."""

    def __init__(self, model: GestureModel | str | Path | None = None,
                 skin: SkinFilterParams = DEFAULT_SKIN_FILTER, max_candidates: int = 3,
                 min_area: int = MIN_AREA, min_margin: float = MIN_MARGIN,
                 retry_skins: tuple[SkinFilterParams, ...] = RETRY_SKIN_FILTERS,
                 retry_margin: float = RETRY_MIN_MARGIN, relook_margin: float = RELOOK_MARGIN,
                 segments: bool = True, part_relook_margin: float = PART_RELOOK_MARGIN,
                 dark_look: bool = DARK_LOOK, balance_look: bool = BALANCE_LOOK) -> None:  # fmt: skip
        if model is None or isinstance(model, (str, Path)):
            model = load_model(model or default_model_path())
        self.model = model
        if model.n_features_in_ != N_FEATURES:
            raise ModelFileError(
                f"model expects {model.n_features_in_} features, this code makes {N_FEATURES}: "
                "it was trained by another version; retrain it with rps-train-elm"
            )
        for box in (skin, *retry_skins):
            box.validate()
        # one OpenCV thread: a 320x240 frame is too small to gain from more, and k-means and
        # reductions split over threads can round differently from run to run; with one
        # thread a frame always gets the same answer
        cv2.setNumThreads(1)
        features.compile_kernels()  # numba: compiled (or loaded from its cache) now, not on the
        hand_finder.compile_kernels()  #   first frame with a hand
        hidden_layer.compile_kernels()
        self.skin = skin
        self.max_candidates = max_candidates
        self.min_area = min_area
        self.min_margin = min_margin
        self.retry_skins = tuple(retry_skins)
        self.retry_margin = retry_margin
        self.relook_margin = relook_margin
        self.part_relook_margin = part_relook_margin
        self.segments = segments
        self.dark_look = dark_look
        self.balance_look = balance_look
        classes = model.classes_.tolist()
        # the columns the margins kernel reads: the hand classes', and none's (-1 without one)
        self._hand_cols = np.array([classes.index(c) for c in HAND_CLASSES if c in classes], np.int64)
        self._none_col = classes.index(NONE) if NONE in classes else -1
        self.margins(np.zeros((1, len(classes)), np.float32))  # compiled (or loaded) now
        # the committee member that reads the shape measures alone screens the candidates (its
        # index; None for a single ELM or a committee without one)
        self.screen_member: int | None = None
        if isinstance(model, ELMCommittee) and len(model.members) > 1 and self._none_col >= 0:
            shape_only = [i for i, sp in enumerate(model.specs) if (sp.start, sp.stop) == (0, N_SHAPE_FEATURES)]
            self.screen_member = shape_only[0] if shape_only else None

    def candidates(self, rgb: np.ndarray) -> tuple[list[Candidate], np.ndarray]:
        """Candidates of a frame and their features (see :func:`frame_candidates`)."""
        return frame_candidates(rgb, self.skin, self.max_candidates, self.min_area)

    def margins(self, scores: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Best hand class index and its margin over "none" for rows of ELM scores."""
        return _hand_margins(np.ascontiguousarray(scores), self._hand_cols, self._none_col)

    def scores(self, feats: np.ndarray) -> np.ndarray:
        """ELM scores (n, n_classes) of candidate features (n, N_FEATURES); none needed for n = 0.

        The same scores :meth:`classify` gives its candidates: those the shape member screens
        out (SHAPE_SCREEN_MARGIN) have that member's scores, the others the committee's.
        """
        if len(feats) == 0:
            return np.zeros((0, len(self.model.classes_)), np.float32)
        if self.screen_member is None:
            return self.model.decision_function(feats)
        hidden = self.model.member_hidden(self.screen_member, feats)
        return self._screened(hidden, lambda keep: feats[keep])

    def _screened(self, hidden: np.ndarray, rows: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
        """Scores of candidates from the shape member's hidden activations ``hidden``: the
        committee's for those the shape member's own scores keep (their full feature rows from
        ``rows(keep)``), that member's own for the others."""
        model, screen = self.model, self.screen_member
        first = model.member_output(screen, hidden)
        keep = self.margins(first)[1] >= SHAPE_SCREEN_MARGIN
        out = first
        if keep.any():
            out = first.copy()
            x = np.ascontiguousarray(rows(keep), dtype=np.float32)
            others = [i for i in range(len(model.members)) if i != screen]
            hidden_of = dict(zip(others, model.members_hidden(others, x), strict=True))
            hidden_of[screen] = hidden[keep]
            out[keep] = model.scores_from_hidden([hidden_of[i] for i in range(len(model.members))])
        return out

    def _candidate_scores(self, cands: list[Candidate], frame: FrameRegions) -> np.ndarray:
        """Scores of a frame's candidates, describing only what the screen keeps in full."""
        if self.screen_member is None or not cands:
            return self.scores(described_candidates(cands, frame)[1])
        shapes = [shape_features(c, frame.grey.shape) for c in cands]
        hidden = self.model.member_hidden(self.screen_member, np.array([f for f, _ in shapes], np.float32))

        def rows(keep: np.ndarray) -> np.ndarray:
            x = np.empty((int(keep.sum()), N_FEATURES), np.float32)
            for row, k in enumerate(np.flatnonzero(keep)):
                x[row, :N_SHAPE_FEATURES] = shapes[k][0]
                x[row, N_SHAPE_FEATURES:] = appearance_features(cands[k], frame.grey, shapes[k][1])
            return x

        return self._screened(hidden, rows)

    def decide(self, feats: np.ndarray,
               alt_of: np.ndarray | None = None) -> tuple[str, int | None, float, np.ndarray | None]:  # fmt: skip
        """(label, chosen row, margin, its scores) for the features of a frame's candidates; with
        ``alt_of`` (:func:`frame_candidates`), the other-palm rows count only where their
        candidate was not a clear hand already, as in :meth:`classify`."""
        scores = self.scores(feats)
        if alt_of is None or len(alt_of) == 0 or (alt_of < 0).all():
            return self.decide_scores(scores)
        rows = np.flatnonzero(rows_read(alt_of, self.margins(scores)[1]))
        label, k, margin, best = self.decide_scores(scores[rows])
        return label, None if k is None else int(rows[k]), margin, best

    def decide_scores(self, scores: np.ndarray) -> tuple[str, int | None, float, np.ndarray | None]:
        """(label, chosen candidate, margin, its scores) for a frame's candidates' ELM scores."""
        return self._decided(scores, *self.margins(scores))

    def _decided(self, scores: np.ndarray, cls: np.ndarray,
                 margin: np.ndarray) -> tuple[str, int | None, float, np.ndarray | None]:  # fmt: skip
        """:meth:`decide_scores` from the rows' scores and their margins (:meth:`margins`)."""
        if len(scores) == 0:
            return NONE, None, -np.inf, None
        k = int(np.argmax(margin))
        if margin[k] <= self.min_margin:
            return NONE, k, float(margin[k]), scores[k]
        return str(self.model.classes_[cls[k]]), k, float(margin[k]), scores[k]

    def classify(self, rgb: np.ndarray) -> GestureResult:
        """Classify one (H, W, 3) uint8 rgb frame.

        The skin regions are scored first; their colour-split parts only when no region is
        already a hand by more than SPLIT_SKIP_MARGIN (see there).  A frame in which no hand is
        found is looked at again through each of ``retry_skins`` in turn (RETRY_SKIN_FILTERS),
        then (``segments``) as the graph segments of its skin mask (SEGMENT_SKIN_FILTER), then
        (``dark_look``), if it is dark, brightened (DARK_LOOK), then (``balance_look``), if its
        colours are cast, white-balanced (BALANCE_LOOK): the first hand found by more than
        ``retry_margin`` is the answer (see :meth:`choose`).
        """
        looks = self.looks(rgb)
        first = self._look(next(looks))
        return self.choose(first, (self._look(frame) for frame in looks))

    def classify_hand(self, rgb: np.ndarray) -> GestureResult:
        """Classify a frame known to show a hand (forced choice among the hand classes): the answer
        of :meth:`classify` when it finds a hand; otherwise the hand class of the candidate, over
        all looks, whose best hand score beats its none score by the widest margin, however small.
        None only for a frame with no candidate at all.  For data sets where every image shows a
        move (``rps-eval-gestures --hands-only``); the gesture node keeps :meth:`classify`.
        Each look is made and scored once: its unforced answer (what :meth:`classify` reads) is
        its forced one with "none" wherever the margin is not above ``min_margin``."""
        forced: list[GestureResult] = []

        def answers(frames: Iterable[FrameRegions]) -> Iterator[GestureResult]:
            for frame in frames:
                guess = self._look(frame, forced=True)
                forced.append(guess)
                yield guess if guess.margin > self.min_margin else replace(guess, label=NONE, box=None)

        looks = answers(self.looks(rgb))
        found = self.choose(next(looks), looks)
        if found.label != NONE:
            return found
        for _ in looks:  # the looks choose did not need
            pass
        hands = [g for g in forced if g.label != NONE]
        return max(hands, key=lambda g: g.margin) if hands else found

    def choose(self, first: GestureResult, later: Iterable[GestureResult]) -> GestureResult:
        """The frame's answer from its first look's and (taken only as needed) its later looks'
        answers (only their ``label``, ``margin`` and ``part`` are read).  A hand at the first look is
        the answer, unless it is weak: its margin is under ``relook_margin``, or it is a colour part
        (``part``) by a margin under ``part_relook_margin``; then the clearest hand over all looks is.
        Otherwise the first hand a retry finds by more than ``retry_margin`` is; none without."""
        weak = first.label != NONE and (
            (self.relook_margin > 0 and first.margin < self.relook_margin)
            or (first.part and first.margin < self.part_relook_margin)
        )
        if first.label != NONE and not weak:
            return first
        best = first
        for k, found in enumerate(later, start=1):
            if self.takes(k, found.label, found.margin):
                if not weak:
                    return found  # a frame without a first-look hand: the first clear one
                if found.margin > best.margin:
                    best = found
        return best

    def looks(self, rgb: np.ndarray) -> Iterator[FrameRegions]:
        """The frame's regions through the skin box, then (made as they are asked for) through
        each retry box whose regions differ from every earlier look's (the same regions would
        give the same candidates, and the same answer), then, with ``segments``, the graph
        segments of the large regions of its SEGMENT_SKIN_FILTER mask (:func:`segment_look`)
        when there are any; then, with ``dark_look``, a dark frame brightened (DARK_LOOK): its
        regions through the skin box and their graph segments; then, with ``balance_look``, a
        frame with a colour cast white-balanced (BALANCE_LOOK): its regions through the skin box.
        Each look carries its ``name`` (FrameRegions.name)."""
        small = half_frame(rgb)
        ycrcb = cv2.cvtColor(small, cv2.COLOR_RGB2YCrCb) if self.retry_skins or self.segments else None
        frame = regions_of(small, self.skin, self.max_candidates, self.min_area, None, ycrcb)
        frame.name = "first"
        yield frame
        seen = [frame]
        for k, box in enumerate(self.retry_skins, start=1):
            retry = regions_of(small, box, self.max_candidates, self.min_area, frame.grey, ycrcb)
            if not any(same_regions(retry, f) for f in seen):
                seen.append(retry)
                retry.name = f"retry {k}"
                yield retry
        if self.segments:
            segmented = segment_look(small, ycrcb, frame.grey, self.min_area)
            if segmented.regions:
                segmented.name = "segments"
                yield segmented
        gain = dark_gain(frame.grey) if self.dark_look else 0.0
        if gain > 0:  # then a dark frame brightened (DARK_LOOK): its skin box look and its segments
            bright = half_frame(cv2.convertScaleAbs(rgb, alpha=gain))
            bright_ycrcb = cv2.cvtColor(bright, cv2.COLOR_RGB2YCrCb)
            lit = regions_of(bright, self.skin, self.max_candidates, self.min_area, None, bright_ycrcb)
            if lit.regions and not any(same_regions(lit, f) for f in seen):
                lit.name = "dark"
                yield lit
            lit_segments = segment_look(bright, bright_ycrcb, lit.grey, self.min_area)
            if lit_segments.regions:
                lit_segments.name = "dark segments"
                yield lit_segments
        gains = cast_gains(rgb) if self.balance_look else None
        if gains is not None:  # last, its white balanced (BALANCE_LOOK), brightened with the dark look
            if gain > 0:
                gains = gains * gain
            balanced = half_frame(cv2.transform(rgb, np.diag(gains)))
            look = regions_of(balanced, self.skin, self.max_candidates, self.min_area)
            if look.regions and not any(same_regions(look, f) for f in seen):
                look.name = "balance"
                yield look

    def takes(self, look: int, label: str, margin: float) -> bool:
        """Whether look number ``look``'s answer is the frame's: a hand on the first look, or a
        hand by more than ``retry_margin`` on a retry."""
        return label != NONE and (look == 0 or margin > self.retry_margin)

    def _palms_scored(self, cands: list[Candidate],
                      frame: FrameRegions) -> tuple[list[Candidate], np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
        """Candidates and their scores, followed by the other palms (and their scores) of those
        that have one and want it read (:func:`other_palm_wanted`); and every row's best hand
        class and margin (:meth:`margins`)."""
        scores = self._candidate_scores(cands, frame)
        cls, margin = self.margins(scores)
        wanted = other_palm_wanted(margin)
        others = [o for c, w in zip(cands, wanted, strict=True) if w and (o := c.other_palm()) is not None]
        if not others:
            return cands, scores, cls, margin
        other_scores = self._candidate_scores(others, frame)
        other_cls, other_margin = self.margins(other_scores)
        return (cands + others, np.concatenate([scores, other_scores]), np.concatenate([cls, other_cls]),
                np.concatenate([margin, other_margin]))  # fmt: skip

    def read_look(self, frame: FrameRegions, forced: bool = False) -> GestureResult:
        """The answer from one of :meth:`looks` (what :meth:`classify` reads from it); ``forced``:
        its clearest candidate's hand class even when the margin is not above ``min_margin``."""
        return self._look(frame, forced)

    def scored_look(self, frame: FrameRegions) -> ScoredLook:
        """Every candidate one look scores, as :meth:`read_look` scores them: the skin regions (and
        the other palms it reads), then, when no region is a hand by more than SPLIT_SKIP_MARGIN,
        the colour parts of the large ones (and their other palms)."""
        cands, scores, cls, margin = self._palms_scored(region_candidate_list(frame), frame)
        n_regions = len(cands)  # the regions' rows (and their other palms'); the parts' come after
        confident = len(scores) > 0 and float(margin.max()) > SPLIT_SKIP_MARGIN
        if not confident and frame.split and any(r.area >= SPLIT_MIN_AREA for r in frame.regions):
            parts, part_scores, part_cls, part_margin = self._palms_scored(part_candidate_list(frame), frame)
            if parts:
                cands = cands + parts
                scores = np.concatenate([scores, part_scores])
                cls, margin = np.concatenate([cls, part_cls]), np.concatenate([margin, part_margin])
        return ScoredLook(cands, scores, cls, margin, n_regions)

    def _look(self, frame: FrameRegions, forced: bool = False) -> GestureResult:
        """The answer from one skin mask's regions (and their colour parts if needed); ``forced``:
        the best candidate's hand class even when its margin is not above ``min_margin``."""
        return self.look_answer(self.scored_look(frame), forced)

    def look_answer(self, look: ScoredLook, forced: bool = False) -> GestureResult:
        """The answer :meth:`read_look` gives from a look's scored candidates (:meth:`scored_look`)."""
        cands, scores, cls, margin, n_regions = look.candidates, look.scores, look.cls, look.margin, look.n_regions
        label, k, best_margin, best = self._decided(scores, cls, margin)
        if forced and label == NONE and k is not None:
            label = str(self.model.classes_[cls[k]])
        named = {} if best is None else {c: float(v) for c, v in zip(self.model.classes_.tolist(), best, strict=True)}
        box = None
        if label != NONE and k is not None:
            box = tuple(int(round(v / WORK_SCALE)) for v in cands[k].box)
        return GestureResult(label, best_margin, box, named, part=box is not None and k >= n_regions)
