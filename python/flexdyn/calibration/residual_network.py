"""The seed's learned residual (seed 004 §2.3, Fig. 3.12; issue 18): a feed-forward network from
joint angles to the pose error left after geometric calibration, in numpy only.

    net = ResidualNetwork(n_inputs=6, n_outputs=3)          # 128-64-32 ReLU, linear output
    net.fit(q_train, error_train, loss="mae", epochs=100)   # Adam (seed eqs 2.20-2.24)
    corrected = predicted + net.predict(q_test)
    net_b = net.copy(); net_b.fit(q_b, error_b, loss="huber")   # transfer: fine-tune on robot B

Inputs and outputs are standardised with the statistics of the first fit; a fine-tune keeps them,
so a network trained on robot A and refined on a few samples of robot B sees B's data in A's
units (the seed's Model B; a network trained on B alone is its Model C).
"""
from __future__ import annotations

import copy as _copy
import sys
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

__all__ = ["ResidualNetwork", "TrainingHistory"]

_LOSSES = ("mae", "mse", "huber")


@dataclass
class TrainingHistory:
    """Per epoch: the training loss and (when validation data are given) the validation loss, both
    in standardised output units."""

    train: List[float] = field(default_factory=list)
    validation: List[float] = field(default_factory=list)


def _loss_and_gradient(kind: str, e: np.ndarray, delta: float) -> Tuple[float, np.ndarray]:
    """Mean loss of the residuals e = prediction - target and its gradient with respect to e."""
    n = e.size
    if kind == "mae":  # seed eq 2.15
        return float(np.abs(e).mean()), np.sign(e) / n
    if kind == "mse":  # seed eq 2.14
        return float((e * e).mean()), 2 * e / n
    small = np.abs(e) <= delta  # seed eq 2.16
    value = np.where(small, 0.5 * e * e, delta * (np.abs(e) - 0.5 * delta))
    return float(value.mean()), np.where(small, e, delta * np.sign(e)) / n


class ResidualNetwork:
    """A fully connected network n_inputs -> hidden (ReLU) -> n_outputs (linear), He-initialised
    from `seed`, trained by Adam on mini-batches."""

    def __init__(self, n_inputs: int, n_outputs: int, hidden: Sequence[int] = (128, 64, 32), seed: int = 0):
        if n_inputs < 1 or n_outputs < 1 or any(h < 1 for h in hidden):
            raise ValueError(f"ResidualNetwork: layer sizes must be >= 1, got {n_inputs}, {list(hidden)}, {n_outputs}")
        rng = np.random.default_rng(seed)
        sizes = [n_inputs, *hidden, n_outputs]
        self.weights = [rng.normal(0, np.sqrt(2 / a), (a, b)) for a, b in zip(sizes[:-1], sizes[1:])]
        self.biases = [np.zeros(b) for b in sizes[1:]]
        self._rng = rng
        self.x_mean: Optional[np.ndarray] = None
        self.x_scale: Optional[np.ndarray] = None
        self.y_mean: Optional[np.ndarray] = None
        self.y_scale: Optional[np.ndarray] = None

    @property
    def n_parameters(self) -> int:
        """Weights and biases (the seed's RR network, 2-128-64-32-6: 10,918)."""
        return int(sum(w.size for w in self.weights) + sum(b.size for b in self.biases))

    def copy(self) -> "ResidualNetwork":
        return _copy.deepcopy(self)

    def _check(self, X: np.ndarray, Y: Optional[np.ndarray] = None) -> Tuple[np.ndarray, Optional[np.ndarray]]:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != self.weights[0].shape[0]:
            raise ValueError(f"ResidualNetwork: inputs have {X.shape[1]} columns, the network takes "
                             f"{self.weights[0].shape[0]}")
        if not np.isfinite(X).all():
            raise ValueError("ResidualNetwork: the inputs are not all finite")
        if Y is not None:
            Y = np.atleast_2d(np.asarray(Y, dtype=float))
            if Y.shape != (X.shape[0], self.weights[-1].shape[1]):
                raise ValueError(f"ResidualNetwork: targets must be {X.shape[0]} x {self.weights[-1].shape[1]}, "
                                 f"got {Y.shape[0]} x {Y.shape[1]}")
            if not np.isfinite(Y).all():
                raise ValueError("ResidualNetwork: the targets are not all finite")
        return X, Y

    def _forward(self, Xs: np.ndarray):
        a, activations = Xs, [Xs]
        for k, (W, b) in enumerate(zip(self.weights, self.biases)):
            z = a @ W + b  # seed eq 2.25
            a = np.maximum(z, 0) if k < len(self.weights) - 1 else z  # ReLU (eq 2.13), linear output
            activations.append(a)
        return activations

    def predict(self, X) -> np.ndarray:
        """The predicted residual at inputs X (K x n_inputs), in the targets' units."""
        if self.x_mean is None:
            raise RuntimeError("ResidualNetwork.predict: the network has not been fitted")
        X, _ = self._check(X)
        out = self._forward((X - self.x_mean) / self.x_scale)[-1]
        return out * self.y_scale + self.y_mean

    def fit(self, X, Y, *, epochs: int = 100, batch_size: int = 64, learning_rate: float = 1e-3,
            loss: str = "mae", huber_delta: float = 1.0, validation: Optional[Tuple[np.ndarray, np.ndarray]] = None,
            beta1: float = 0.9, beta2: float = 0.999, epsilon: float = 1e-8, progress: Optional[bool] = None
            ) -> TrainingHistory:
        """Trains on inputs X (K x n_inputs) and targets Y (K x n_outputs) and returns the loss
        history; the first call fixes the standardisation, later calls (fine-tuning) keep it.
        Keeps the weights of the epoch with the lowest validation loss when validation is given."""
        if loss not in _LOSSES:
            raise ValueError(f"ResidualNetwork.fit: loss must be one of {_LOSSES}, not {loss!r}")
        if epochs < 1 or batch_size < 1 or not learning_rate > 0:
            raise ValueError("ResidualNetwork.fit: epochs and batch_size must be >= 1 and learning_rate > 0")
        X, Y = self._check(X, Y)
        if self.x_mean is None:
            self.x_mean, self.x_scale = X.mean(0), np.where(X.std(0) > 0, X.std(0), 1.0)
            self.y_mean, self.y_scale = Y.mean(0), np.where(Y.std(0) > 0, Y.std(0), 1.0)
        Xs, Ys = (X - self.x_mean) / self.x_scale, (Y - self.y_mean) / self.y_scale
        if validation is not None:
            Xv, Yv = self._check(*validation)
            Xv, Yv = (Xv - self.x_mean) / self.x_scale, (Yv - self.y_mean) / self.y_scale
        params = self.weights + self.biases
        m = [np.zeros_like(p) for p in params]
        v = [np.zeros_like(p) for p in params]
        history, best, best_params, t = TrainingHistory(), np.inf, None, 0
        show = sys.stderr.isatty() if progress is None else progress
        for epoch in range(epochs):
            order = self._rng.permutation(len(Xs))
            total = 0.0
            for start in range(0, len(Xs), batch_size):
                idx = order[start:start + batch_size]
                acts = self._forward(Xs[idx])
                value, grad = _loss_and_gradient(loss, acts[-1] - Ys[idx], huber_delta)
                total += value * len(idx)
                grads_w, grads_b = [None] * len(self.weights), [None] * len(self.weights)
                for k in range(len(self.weights) - 1, -1, -1):  # back-propagation, seed eqs 2.28-2.30
                    grads_w[k] = acts[k].T @ grad
                    grads_b[k] = grad.sum(0)
                    if k > 0:
                        grad = (grad @ self.weights[k].T) * (acts[k] > 0)
                t += 1
                for p, g, mk, vk in zip(params, grads_w + grads_b, m, v):  # Adam, seed eqs 2.20-2.24
                    mk *= beta1
                    mk += (1 - beta1) * g
                    vk *= beta2
                    vk += (1 - beta2) * g * g
                    p -= learning_rate * (mk / (1 - beta1 ** t)) / (np.sqrt(vk / (1 - beta2 ** t)) + epsilon)
            history.train.append(total / len(Xs))
            if validation is not None:
                val, _ = _loss_and_gradient(loss, self._forward(Xv)[-1] - Yv, huber_delta)
                history.validation.append(val)
                if val < best:
                    best, best_params = val, [p.copy() for p in params]
            if show:
                tail = f", validation {history.validation[-1]:.4g}" if validation is not None else ""
                print(f"\r  epoch {epoch + 1}/{epochs}: loss {history.train[-1]:.4g}{tail}   ", end="", file=sys.stderr)
        if show:
            print(file=sys.stderr)
        if best_params is not None:
            for p, b in zip(params, best_params):
                p[...] = b
        return history
