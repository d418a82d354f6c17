"""The fitting objective: a conditional log-likelihood of the human choice among its alternatives.

Each contrast is read as a choice among the human fingering of a window and its
alternatives, with probabilities proportional to ``exp(-cost)`` (a conditional
logit, as in learning-to-rank and the pseudo-likelihood of a CRF).  The weights
are ``theta = theta0 * exp(scale + u)``: ``scale`` is free, ``u`` is pulled
towards 0 (the starting weights) by a Gaussian prior of width ``spread``, so a
weight moves far from the hand-set value only when the data ask for it.  The
negative log-likelihood is smooth and cheap; L-BFGS-B minimises it.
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

    def margins(self, theta: np.ndarray) -> np.ndarray:
        """Cost of each alternative minus the human's (S, A); -inf where padded."""
        human = self.human @ theta + self.fixed_human
        others = self.others @ theta + self.fixed_others
        return np.where(self.mask, others - human[:, None], -np.inf)


def choice_loss(stacked: Stacked, theta: np.ndarray) -> tuple[float, np.ndarray]:
    """Mean negative log-probability of the human choice, and its gradient in theta."""
    margins = stacked.margins(theta)
    logits = np.concatenate([np.zeros((len(margins), 1)), np.where(stacked.mask, -margins, -np.inf)], axis=1)
    norm = logsumexp(logits, axis=1)
    probs = np.exp(logits - norm[:, None])[:, 1:]  # probability of each alternative
    # d(-log p_human)/d theta = sum_a p_a (phi_human - phi_a)
    diff = stacked.human[:, None, :] - stacked.others
    grad = np.einsum("sa,saf->f", probs, diff) / len(margins)
    return float(norm.mean()), grad


def human_cheapest(stacked: Stacked, theta: np.ndarray) -> float:
    """Share of contrasts in which the human fingering costs less than every alternative."""
    return float((np.where(stacked.mask, stacked.margins(theta), np.inf).min(axis=1) > 0).mean())


def fit_theta(stacked: Stacked, theta0: np.ndarray, spread: float = 1.0) -> tuple[np.ndarray, float]:
    """Weights minimising the mean choice loss plus the prior; returns (theta, final loss).

    ``theta0`` (F,) must be positive; ``spread`` is the prior's width in log units
    (1.0: a weight rarely moves by more than a factor e from theta0).
    """
    theta0 = np.asarray(theta0, dtype=float)
    n = len(theta0)
    penalty = 1.0 / (spread * spread * len(stacked.human))

    def objective(z):
        scale, u = z[0], z[1:]
        theta = theta0 * np.exp(scale + u)
        loss, grad = choice_loss(stacked, theta)
        chain = grad * theta
        value = loss + 0.5 * penalty * float(u @ u)
        return value, np.concatenate([[chain.sum()], chain + penalty * u])

    result = minimize(objective, np.zeros(n + 1), jac=True, method="L-BFGS-B",
                      bounds=[(-5.0, 5.0)] * (n + 1), options={"maxiter": 500})
    scale, u = result.x[0], result.x[1:]
    return theta0 * np.exp(scale + u), float(result.fun)
