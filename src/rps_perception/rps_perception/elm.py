"""Extreme learning machine (Huang et al. 2006), the classifier of the paper's section II.D.

A single hidden layer with random, fixed input weights; only the output weights are learnt, in
closed form, by regularised least squares (ridge regression on one-hot targets).

With ``n_components`` set, the standardised inputs are first projected onto their leading
principal axes (not whitened).  Random Gaussian input weights are rotation invariant, so this is
the same random layer restricted to the subspace that holds most of the inputs' variance: on the
gesture features 150 of 391 axes keep 93 % of it and the frame accuracy, and the hidden layer
reads a 2.4 MB weight matrix per frame instead of 6.3 MB (its time is that of streaming the
weights through the cache: 0.9 -> 0.35 ms cold).

With ``mirror`` set (a permutation of the inputs that maps each to its value in the mirror image,
and back), the hidden layer is made invariant to the mirror: each unit's activation is the mean of
its activations for the input and for its mirror image.  A left hand and a right hand, or a palm
and a back, then light the same units (docs/perception.md).  The interface
follows scikit-learn: hyper-parameters in ``__init__``, ``fit`` / ``predict``, learnt state in
attributes ending in ``_``, ``random_state`` for reproducibility.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
import zlib
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import scipy.linalg
from rps_common.files import atomic_write_bytes

from rps_perception import hidden_layer

MODEL_FORMAT = "rps-elm"
MODEL_VERSION = 3  # 2 added the input projection, 3 the mirror; older files (neither) still load
FIT_BLOCK = 16384  # rows of the hidden matrix formed at a time while fitting (memory, not results)
MIRROR_BLOCK = 2048  # rows taken with their mirror images at a time (memory, not results)
REFINE_STEPS = 4  # iterative refinement of the float32 Cholesky solve (ridge_solve): one step brings
REFINE_TOLERANCE = 1e-8  # the residual to 4e-10 of the right-hand side on a 7500-unit system
_ARRAYS = ("mean_", "scale_", "projection_", "input_weights_", "biases_", "output_weights_")


class ModelFileError(ValueError):
    """A model file that is missing, damaged, or not an rps ELM; the message says which."""


class ExtremeLearningMachine:
    """ELM classifier.

    Parameters
    ----------
    n_hidden : int
        Hidden units (random features).
    alpha : float
        Ridge penalty on the output weights (relative to the mean of diag(H^T H)).
    activation : {"tanh", "sigmoid", "relu"}
        Hidden non-linearity.
    random_state : int
        Seed of the random input layer.
    n_components : int or None
        Principal axes the standardised inputs are projected onto before the random layer
        (None: all inputs, no projection).
    mirror : sequence of int or None
        The inputs' mirror map: input ``i`` of the mirror image is input ``mirror[i]``.  It must be
        a permutation that is its own inverse.  With it, every hidden activation is the mean over
        the input and its mirror image (None: no mirror).
    """

    def __init__(self, n_hidden: int = 1500, alpha: float = 1e-3, activation: str = "tanh", random_state: int = 0,
                 n_components: int | None = None, mirror: Sequence[int] | None = None):  # fmt: skip
        if n_hidden < 1:
            raise ValueError(f"n_hidden={n_hidden} must be >= 1")
        if alpha < 0:
            raise ValueError(f"alpha={alpha} must be >= 0")
        if activation not in ("tanh", "sigmoid", "relu"):
            raise ValueError(f"activation={activation!r} must be tanh, sigmoid or relu")
        if n_components is not None and n_components < 1:
            raise ValueError(f"n_components={n_components} must be >= 1 or None")
        self.n_hidden = int(n_hidden)
        self.n_components = None if n_components is None else int(n_components)
        self.mirror = None if mirror is None else check_mirror(mirror)
        self.alpha = float(alpha)
        self.activation = activation
        self.random_state = int(random_state)
        self.meta: dict = {}

    # ------------------------------------------------------------------ learning
    def _prepare(self) -> None:
        """Fold standardisation and projection into one map: x @ in_map + in_offset (None
        without a projection, where the map would only scale)."""
        self._mirror_index = None if self.mirror is None else np.array(self.mirror, np.intp)
        self._in_map = self._in_offset = self._pair_map = self._pair_offset = None
        if self.projection_.shape[1] < self.projection_.shape[0]:
            in_map = self.projection_ / self.scale_[:, None]
            self._in_map = np.ascontiguousarray(in_map, dtype=np.float32)
            self._in_offset = (-self.mean_ @ in_map).astype(np.float32)
            if self._mirror_index is not None:  # the mirror image's projection is the map with its
                #   rows permuted (the mirror is its own inverse): both in one product
                self._pair_map = np.ascontiguousarray(np.hstack([self._in_map, self._in_map[self._mirror_index]]))
                self._pair_offset = np.concatenate([self._in_offset, self._in_offset])

    def _hidden(self, x: np.ndarray) -> np.ndarray:
        if self.mirror is None:
            return self._activations(x)
        if len(x) <= MIRROR_BLOCK:  # a frame's candidates: one pass, no loop and no second array
            return self._mirror_mean(x)
        # a training set's thousands in blocks, through one buffer: each new array of that size
        # would cost its page faults again
        out = np.empty((len(x), self.n_hidden), np.float32)
        buffer = np.empty((2 * MIRROR_BLOCK, self.n_hidden), np.float32)
        for i in range(0, len(x), MIRROR_BLOCK):
            rows = x[i : i + MIRROR_BLOCK]
            self._mirror_mean(rows, buffer[: 2 * len(rows)], out[i : i + len(rows)])
        return out

    def _mirror_mean(self, rows: np.ndarray, buffer: np.ndarray | None = None,
                     out: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
        """The mean of the activations of ``rows`` and of their mirror images, in one pass (the
        weights are streamed through the cache once); in ``buffer`` (2n rows) and ``out`` if given."""
        n = len(rows)
        if self._pair_map is not None:
            both = self.activate(self.paired_inputs(rows), buffer)  # row 2i: rows[i], 2i + 1: its mirror
            mean = np.add(both[0::2], both[1::2], out=out)
        else:
            both = self._activations(np.concatenate([rows, rows[:, self._mirror_index]]), buffer)
            mean = np.add(both[:n], both[n:], out=both[:n] if out is None else out)
        mean *= 0.5
        return mean

    @property
    def pairs_mirror(self) -> bool:
        """Whether :meth:`paired_inputs` applies: a member with a projection and a mirror."""
        return getattr(self, "_pair_map", None) is not None

    def paired_inputs(self, rows: np.ndarray) -> np.ndarray:
        """(2n, n_components) float32: the projected inputs of ``rows`` (n, d) and of their mirror
        images, interleaved (row 2i is rows[i]'s, row 2i + 1 its mirror image's); for a member
        with a projection and a mirror only.  :meth:`activate` of it, averaged in pairs, is the
        hidden layer."""
        z = rows @ self._pair_map
        z += self._pair_offset
        return z.reshape(2 * len(rows), -1)

    def _activations(self, x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """The hidden activations of inputs ``x``, written into ``out`` if given."""
        if self._in_map is None:
            return self.activate((x - self.mean_) / self.scale_, out)
        return self.activate(x @ self._in_map + self._in_offset, out)

    def activate(self, z_in: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """The random layer and activation of inputs already standardised and projected (written
        into ``out`` if given)."""
        z = hidden_layer.layer_product(z_in, self.input_weights_, out)
        if self.activation == "tanh":  # the biases and tanh in one pass, in place
            return hidden_layer.bias_tanh(z, self.biases_)
        z += self.biases_  # in place: a second array of a training block's size costs its page faults
        if self.activation == "sigmoid":
            return 1.0 / (1.0 + np.exp(-z))
        return np.maximum(z, 0.0, out=z)

    def fit(self, x: np.ndarray, y: np.ndarray, classes: list[str] | None = None,
            sample_weight: np.ndarray | None = None) -> ExtremeLearningMachine:  # fmt: skip
        """Learn from features ``x`` (n, d) and labels ``y`` (n,); ``classes`` fixes their order.

        ``sample_weight`` (n,) weights each example's squared error (a weighted ELM, Zong et al.
        2013): weights of 1 / class frequency let a rare class count as much as a common one.
        """
        x, targets, sw = self.init_layer(x, y, classes, sample_weight)
        gram, rhs = weighted_gram(self._hidden, x, targets, sw, self.n_hidden)
        self.output_weights_ = ridge_solve(gram, rhs, self.alpha)
        return self

    def init_layer(self, x: np.ndarray, y: np.ndarray, classes: list[str] | None = None,
                   sample_weight: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
        """Everything :meth:`fit` sets before the output weights: the classes, the inputs'
        standardisation and projection, and the random layer.  Returns ``x`` as float32, the
        one-hot targets (+1 / -1) and the weights (mean 1) the output layer is fitted with."""
        x = np.asarray(x, dtype=np.float32)
        y = np.asarray(y)
        if x.ndim != 2 or len(x) != len(y) or len(x) == 0:
            raise ValueError(f"fit needs x of shape (n, d) and y of shape (n,), got {x.shape} and {y.shape}")
        if not np.all(np.isfinite(x)):
            raise ValueError("fit: features contain NaN or Inf")
        self.classes_ = np.array(classes if classes is not None else sorted(set(y.tolist())))
        index = {c: i for i, c in enumerate(self.classes_.tolist())}
        missing = sorted(set(y.tolist()) - set(index))
        if missing:
            raise ValueError(f"fit: labels {missing} are not among classes {self.classes_.tolist()}")
        rng = np.random.Generator(np.random.PCG64(self.random_state))
        d = x.shape[1]
        if self.mirror is not None and len(self.mirror) != d:
            raise ValueError(f"fit: the mirror maps {len(self.mirror)} inputs, x has {d}")
        self.mean_ = x.mean(axis=0)
        self.scale_ = np.maximum(x.std(axis=0), 1e-6).astype(np.float32)
        self.projection_ = _principal_axes(x, self.mean_, self.scale_, self.n_components)
        self._prepare()
        k = self.projection_.shape[1]
        # the random layer is kept at float16 precision (it needs none more), which halves the
        # model file; the weights are rounded before the output layer is fitted to them
        w = rng.standard_normal((k, self.n_hidden)) / np.sqrt(d)  # 1 / sqrt(d) with or without
        #   the projection: the same random layer, restricted to the principal subspace
        self.input_weights_ = w.astype(np.float16).astype(np.float32)
        self.biases_ = rng.uniform(-1.0, 1.0, self.n_hidden).astype(np.float32)
        targets = np.full((len(y), len(self.classes_)), -1.0, np.float32)
        targets[np.arange(len(y)), [index[v] for v in y.tolist()]] = 1.0
        if sample_weight is None:
            sw = np.ones(len(y))
        else:
            sw = np.asarray(sample_weight, dtype=np.float64)
            if sw.shape != (len(y),) or not np.all(np.isfinite(sw)) or np.any(sw < 0) or sw.sum() <= 0:
                raise ValueError(f"fit: sample_weight must be (n,) finite, >= 0 and not all 0, got {sw.shape}")
            sw = sw * (len(sw) / sw.sum())
        return x, targets, sw

    def hidden(self, x: np.ndarray) -> np.ndarray:
        """Hidden-layer activations (n, n_hidden) of inputs ``x`` (n, d), float32 (available once
        :meth:`init_layer` has run, before the output layer is fitted)."""
        if not hasattr(self, "input_weights_"):
            raise RuntimeError("ExtremeLearningMachine has no hidden layer yet; call fit() or load()")
        x = np.atleast_2d(np.asarray(x, dtype=np.float32))
        if x.shape[1] != self.mean_.shape[0]:
            raise ValueError(f"expected {self.mean_.shape[0]} features, got {x.shape[1]}")
        return self._hidden(x)

    # ------------------------------------------------------------------ prediction
    def decision_function(self, x: np.ndarray) -> np.ndarray:
        """Output scores (n, n_classes); the larger, the more likely the class."""
        self._check_fitted()
        return self.hidden(x) @ self.output_weights_

    def predict(self, x: np.ndarray) -> np.ndarray:
        """Class labels (n,)."""
        return self.classes_[np.argmax(self.decision_function(x), axis=1)]

    @property
    def n_features_in_(self) -> int:
        """Number of input features the model takes."""
        self._check_fitted()
        return int(self.mean_.shape[0])

    def _check_fitted(self) -> None:
        if not hasattr(self, "output_weights_"):
            raise RuntimeError("ExtremeLearningMachine is not fitted; call fit() or load()")

    # ------------------------------------------------------------------ persistence
    def state(self) -> tuple[dict, dict[str, np.ndarray]]:
        """(header, arrays) that :meth:`from_state` rebuilds the model from (what a file holds)."""
        self._check_fitted()
        header = {
            "format": MODEL_FORMAT, "version": MODEL_VERSION, "n_hidden": self.n_hidden, "alpha": self.alpha,
            "activation": self.activation, "random_state": self.random_state, "n_components": self.n_components,
            "mirror": None if self.mirror is None else list(self.mirror), "classes": self.classes_.tolist(),
            "meta": self.meta,
        }  # fmt: skip
        arrays = {k: getattr(self, k) for k in _ARRAYS}
        arrays["input_weights_"] = arrays["input_weights_"].astype(np.float16)  # exact: see fit
        return header, arrays

    @classmethod
    def from_state(cls, header: dict, arrays: dict[str, np.ndarray], where: str = "model") -> ExtremeLearningMachine:
        """The model of a :meth:`state`; raises :class:`ModelFileError` (naming ``where``) when the
        header or the arrays are not a consistent rps ELM."""
        if header.get("format") != MODEL_FORMAT or header.get("version") not in (1, 2, MODEL_VERSION):
            raise ModelFileError(
                f"{where}: format {header.get('format')!r} v{header.get('version')}, "
                f"expected {MODEL_FORMAT} v{MODEL_VERSION}"
            )
        arrays = dict(arrays)
        missing = [k for k in _ARRAYS if k not in arrays and (k != "projection_" or header["version"] != 1)]
        if missing:
            raise ModelFileError(f"{where}: arrays {missing} missing")
        try:
            model = cls(header["n_hidden"], header["alpha"], header["activation"], header["random_state"],
                        header.get("n_components"), header.get("mirror"))  # fmt: skip
        except ValueError as exc:
            raise ModelFileError(f"{where}: {exc}") from None
        model.meta = header.get("meta", {})
        model.classes_ = np.array(header["classes"])
        d = arrays["mean_"].shape[0] if arrays["mean_"].ndim == 1 else -1
        if "projection_" not in arrays:  # a version 1 file: no projection
            arrays["projection_"] = np.eye(max(d, 0), dtype=np.float32)
        k, hdim = arrays["input_weights_"].shape
        shapes_ok = (
            hdim == model.n_hidden and arrays["scale_"].shape == (d,) and arrays["projection_"].shape == (d, k)
            and arrays["biases_"].shape == (hdim,) and arrays["output_weights_"].shape == (hdim, len(model.classes_))
        )  # fmt: skip
        if not shapes_ok:
            raise ModelFileError(f"{where}: array shapes do not fit together")
        if model.mirror is not None and len(model.mirror) != d:
            raise ModelFileError(f"{where}: the mirror maps {len(model.mirror)} inputs, the model takes {d}")
        if not all(np.all(np.isfinite(arrays[k])) for k in _ARRAYS):
            raise ModelFileError(f"{where}: model contains NaN or Inf")
        for name in _ARRAYS:
            setattr(model, name, arrays[name].astype(np.float32))
        model._prepare()
        return model

    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the model to one ``.npz`` file atomically (temp file, fsync, rename)."""
        header, arrays = self.state()
        return write_model_file(path, header, arrays)

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> ExtremeLearningMachine:
        """Read a model written by :meth:`save`; raises :class:`ModelFileError` on a bad file."""
        header, arrays = read_model_file(path)
        return cls.from_state(header, arrays, str(path))


def check_mirror(mirror: Sequence[int]) -> tuple[int, ...]:
    """``mirror`` as a tuple, after checking that it is a permutation that is its own inverse (a
    mirror image's mirror image is the original); ValueError naming the fault otherwise."""
    index = np.asarray(mirror)
    if index.ndim != 1 or len(index) == 0 or not np.issubdtype(index.dtype, np.integer):
        raise ValueError(f"mirror must be a non-empty sequence of ints, got {index.dtype} of shape {index.shape}")
    if not np.array_equal(np.sort(index), np.arange(len(index))):
        raise ValueError(f"mirror must be a permutation of 0..{len(index) - 1}")
    if not np.array_equal(index[index], np.arange(len(index))):
        raise ValueError("mirror must be its own inverse (mirroring twice gives the input back)")
    return tuple(int(i) for i in index)


def write_model_file(path: str | os.PathLike[str], header: dict, arrays: dict[str, np.ndarray]) -> Path:
    """One compressed ``.npz``: a JSON header and the arrays, written atomically."""
    buf = io.BytesIO()
    np.savez_compressed(buf, header=np.array(json.dumps(header)), **arrays)
    return atomic_write_bytes(path, buf.getvalue())


def read_model_file(path: str | os.PathLike[str]) -> tuple[dict, dict[str, np.ndarray]]:
    """(header, arrays) of a file written by :func:`write_model_file`; :class:`ModelFileError`
    when it is missing or not such a file."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            header = json.loads(str(data["header"]))
            arrays = {k: data[k] for k in data.files if k != "header"}
    except FileNotFoundError:
        raise ModelFileError(f"{path}: no such model file") from None
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, zlib.error, json.JSONDecodeError) as exc:
        raise ModelFileError(f"{path}: not a readable rps ELM model ({exc})") from None
    if not isinstance(header, dict):
        raise ModelFileError(f"{path}: not a readable rps ELM model (header is not a mapping)")
    return header, arrays


def weighted_gram(hidden: Callable[[np.ndarray], np.ndarray], x: np.ndarray, targets: np.ndarray,
                  sw: np.ndarray, n_hidden: int) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """H^T W H and H^T W T for the hidden activations H = ``hidden(x)``, targets T and row weights
    W = ``sw``, summed over blocks of FIT_BLOCK rows: the hidden matrix of a large training set
    (150k regions x 7500 units) would not fit in memory at once.

    Each block's Gram matrix is (sqrt(W) H)^T (sqrt(W) H), the product of one matrix with its
    own transpose, which BLAS forms as a symmetric rank-k update in about 0.6 of a general
    product's time; the products are in float32 and summed in float64 (a block's sum of 16k
    products loses nothing the ridge penalty would not swamp).
    """
    gram = np.zeros((n_hidden, n_hidden))
    rhs = np.zeros((n_hidden, targets.shape[1]))
    for i in range(0, len(x), FIT_BLOCK):
        root = hidden(x[i : i + FIT_BLOCK])
        w = np.sqrt(sw[i : i + FIT_BLOCK, None]).astype(np.float32)
        root *= w  # in place: a second array of the block's size would cost its page faults again
        gram += root.T @ root
        rhs += root.T @ (targets[i : i + FIT_BLOCK] * w)  # H^T W T = (sqrt(W) H)^T (sqrt(W) T)
    return gram, rhs


def ridge_solve(gram: np.ndarray, rhs: np.ndarray, alpha: float) -> np.ndarray:
    """Output weights (float32) solving (G + alpha * mean(diag G) * I) beta = rhs.

    G + ridge I is symmetric positive definite, so a Cholesky factorisation serves.  It is made
    in float32, at half the time of float64 (a 7500-unit system: 2.0 against 3.5 s on one core),
    and REFINE_STEPS rounds of iterative refinement with float64 residuals bring the solution to
    float64 accuracy: the weights are kept as float32 anyway.  If refinement does not get the
    residual down (an ill-conditioned system), the float64 Cholesky solve is used; with almost no
    ridge G can be singular in floating point, then least squares.
    """
    ridge = alpha * float(np.mean(np.diag(gram))) + 1e-10
    diagonal = np.diag_indices_from(gram)
    scale = float(np.linalg.norm(rhs)) or 1.0
    try:
        low = gram.astype(np.float32)
        low[diagonal] += ridge
        factor = scipy.linalg.cho_factor(low, overwrite_a=True)
        beta = scipy.linalg.cho_solve(factor, rhs.astype(np.float32)).astype(np.float64)
        for _ in range(REFINE_STEPS):
            residual = rhs - (gram @ beta + ridge * beta)  # in float64, without a copy of G + ridge I
            if np.linalg.norm(residual) <= REFINE_TOLERANCE * scale:
                return beta.astype(np.float32)
            beta += scipy.linalg.cho_solve(factor, residual.astype(np.float32))
    except np.linalg.LinAlgError:
        pass  # not positive definite in float32: the float64 solve below decides
    a = gram.copy()
    a[diagonal] += ridge
    try:
        beta = scipy.linalg.solve(a, rhs, assume_a="pos")
    except np.linalg.LinAlgError:
        beta = np.linalg.lstsq(a, rhs, rcond=None)[0]
    return beta.astype(np.float32)


def _principal_axes(x: np.ndarray, mean: np.ndarray, scale: np.ndarray, n_components: int | None) -> np.ndarray:
    """(d, k) leading principal axes of the inputs ``x`` (n, d) standardised by ``mean`` and
    ``scale``, columns of unit length with their largest entry positive (so that a fit does not
    depend on the eigen-solver's sign convention); the identity when ``n_components`` is None
    or >= d."""
    d = x.shape[1]
    if n_components is None or n_components >= d:
        return np.eye(d, dtype=np.float32)
    cov = np.zeros((d, d))
    for i in range(0, len(x), FIT_BLOCK):
        block = (x[i : i + FIT_BLOCK] - mean) / scale
        cov += block.T @ block
    _, vectors = np.linalg.eigh(cov)  # ascending eigenvalues
    axes = vectors[:, ::-1][:, :n_components]
    signs = np.sign(axes[np.argmax(np.abs(axes), axis=0), np.arange(n_components)])
    return (axes * signs).astype(np.float32)
