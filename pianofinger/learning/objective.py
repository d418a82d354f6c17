"""The fitting objective: a conditional log-likelihood of the human choice among its alternatives.

Each contrast is read as a choice among the human fingering of a window and its
alternatives, with probabilities proportional to ``exp(-cost)`` (a conditional
logit, as in learning-to-rank and the pseudo-likelihood of a CRF).  The weights
are ``theta = theta0 * exp(scale + u)``: ``scale`` is free, ``u`` is pulled
towards 0 (the starting weights) by a Gaussian prior of width ``spread``, so a
weight moves far from the hand-set value only when the data ask for it.  The
negative log-likelihood is smooth and cheap; L-BFGS-B minimises it.

A few windows dominate the plain mean: ones in which the model prices the human
fingering far above an alternative (a stretched pose that ends just within the
reach tolerance, a thumb that cannot follow its planned flight), with losses in
the thousands of nats.  On PIG 031-150, at the plain fit's optimum from the
hand-set start, the top 1 % of training windows carry 78 % of the mean
(docs/learning.md).  Fitted to those, the weights serve the
typical window poorly, and L-BFGS-B stops in different places from different
starts.  So each window's loss ``l`` counts as ``c log(1 + l / c)`` (a Cauchy,
or Lorentzian, loss of robust regression): ``l`` itself for small losses,
growing only logarithmically beyond the scale ``c`` (nats).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize
from scipy.special import logsumexp

from pianofinger.learning.contrasts import Contrast


@dataclass(frozen=True)
class Stacked:
    """Contrasts as padded arrays: human (S, F), others (S, A, F), their fixed costs, and a
    mask (S, A) of the real alternatives."""

    human: np.ndarray
    others: np.ndarray
    fixed_human: np.ndarray
    fixed_others: np.ndarray
    mask: np.ndarray

    @classmethod
    def of(cls, contrasts: list[Contrast]) -> Stacked:
        """Stack contrasts (at least one)."""
        width = max(len(c.others) for c in contrasts)
        features = len(contrasts[0].human)
        others = np.zeros((len(contrasts), width, features))
        fixed_others = np.zeros((len(contrasts), width))
        mask = np.zeros((len(contrasts), width), dtype=bool)
        for s, c in enumerate(contrasts):
            others[s, :len(c.others)] = c.others
            fixed_others[s, :len(c.others)] = c.fixed_others
            mask[s, :len(c.others)] = True
        return cls(np.array([c.human for c in contrasts]), others, np.array([c.fixed_human for c in contrasts]),
                   fixed_others, mask)

    def without_last(self, count: int, theta: np.ndarray) -> Stacked:
        """The same contrasts with the last ``count`` features dropped, their cost under
        ``theta`` moved into the fixed costs (for fitting the other weights alone)."""
        keep = self.human.shape[1] - count
        tail = theta[keep:]
        return Stacked(self.human[:, :keep], self.others[:, :, :keep], self.fixed_human + self.human[:, keep:] @ tail,
                       self.fixed_others + self.others[:, :, keep:] @ tail, self.mask)

    def margins(self, theta: np.ndarray) -> np.ndarray:
        """Cost of each alternative minus the human's (S, A); -inf where padded."""
        human = self.human @ theta + self.fixed_human
        others = self.others @ theta + self.fixed_others
        return np.where(self.mask, others - human[:, None], -np.inf)


#: The default scale (nats) of the robust loss; chosen on the held-out training pieces
#: (docs/learning.md).
ROBUST_SCALE = 3.0


def window_losses(stacked: Stacked, theta: np.ndarray) -> np.ndarray:
    """Negative log-probability (nats) of the human choice in each contrast (S,)."""
    return _losses_and_probabilities(stacked, theta)[0]


def choice_loss(stacked: Stacked, theta: np.ndarray, robust: float | None = None) -> tuple[float, np.ndarray]:
    """Mean negative log-probability of the human choice, and its gradient in theta; with
    ``robust`` = c (nats), the mean of ``c log(1 + loss / c)`` over the contrasts instead."""
    losses, probs = _losses_and_probabilities(stacked, theta)
    # d(-log p_human)/d theta = sum_a p_a (phi_human - phi_a)
    diff = stacked.human[:, None, :] - stacked.others
    if robust is None:
        return float(losses.mean()), np.einsum("sa,saf->f", probs, diff) / len(losses)
    slope = 1.0 / (1.0 + losses / robust)
    grad = np.einsum("s,sa,saf->f", slope, probs, diff) / len(losses)
    return float((robust * np.log1p(losses / robust)).mean()), grad


def _losses_and_probabilities(stacked: Stacked, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    margins = stacked.margins(theta)
    logits = np.concatenate([np.zeros((len(margins), 1)), np.where(stacked.mask, -margins, -np.inf)], axis=1)
    norm = logsumexp(logits, axis=1)
    return norm, np.exp(logits - norm[:, None])[:, 1:]  # the loss, and the probability of each alternative


def human_cheapest(stacked: Stacked, theta: np.ndarray) -> float:
    """Share of contrasts in which the human fingering costs less than every alternative."""
    return float((np.where(stacked.mask, stacked.margins(theta), np.inf).min(axis=1) > 0).mean())


def fit_theta(stacked: Stacked, theta0: np.ndarray, spread: float = 1.0,
              robust: float | None = ROBUST_SCALE, linear: int = 0,
              linear_spread: float = 1.0) -> tuple[np.ndarray, float]:
    """Weights minimising the mean (robust) choice loss plus the prior; returns (theta, final
    objective).

    ``theta0`` (F,) holds the starting weights, the first ``F - linear`` positive;
    ``spread`` is the prior's width for those in log units (1.0: a weight rarely
    moves by more than a factor e from theta0); ``robust`` the scale (nats) of the
    robust loss, None for the plain mean (see the module docstring).  The last
    ``linear`` weights are plain numbers, neither scaled nor kept positive, with a
    Gaussian prior of width ``linear_spread`` (nats) around their start.
    """
    theta0 = np.asarray(theta0, dtype=float)
    n = len(theta0) - linear
    penalty = 1.0 / (spread * spread * len(stacked.human))
    linear_penalty = 1.0 / (linear_spread * linear_spread * len(stacked.human))

    def weights(z):
        return np.concatenate([theta0[:n] * np.exp(z[0] + z[1:n + 1]), theta0[n:] + z[n + 1:]])

    def objective(z):
        u, v = z[1:n + 1], z[n + 1:]
        theta = weights(z)
        loss, grad = choice_loss(stacked, theta, robust)
        chain = grad[:n] * theta[:n]
        value = loss + 0.5 * penalty * float(u @ u) + 0.5 * linear_penalty * float(v @ v)
        return value, np.concatenate([[chain.sum()], chain + penalty * u, grad[n:] + linear_penalty * v])

    bounds = [(-5.0, 5.0)] * (n + 1) + [(None, None)] * linear
    result = minimize(objective, np.zeros(n + 1 + linear), jac=True, method="L-BFGS-B",
                      bounds=bounds, options={"maxiter": 1000})
    return weights(result.x), float(result.fun)
