"""Checks of chapter 4 (learning from instruction and evaluation), and of writing the instruction update yourself."""

import warnings
from functools import lru_cache

import numpy as np
import torch

from ..core.learning import Learner, LearnerConfig, instruction_nll
from ..core.planning import soft_value_iteration
from ..core.worlds import Action, Feature, GridWorld, paper_world
from . import register
from .implement import Case, Mistake, Output, WrongReturn, function_verdict, random_grid, random_world

#: The chapter's corridor: yellow, white, green.
CORRIDOR = "3 0 4"


@register(
    "ex-learn-three-sweeps",
    tolerance=1e-6,
    hint="the mean over the five actions from the white cell weighs the white cell's gradient three times.",
)
def _three_sweep_gradient():
    corridor = GridWorld(CORRIDOR, name="corridor")
    w = torch.zeros(corridor.n_features, dtype=torch.float64, requires_grad=True)
    plan = soft_value_iteration(corridor, w, iterations=3)
    (grad,) = torch.autograd.grad(plan.log_policy[corridor.state(0, 1), Action.RIGHT], w)
    return grad.numpy()


@register(
    "ex-learn-sign",
    hint="f < 0 steps against grad log pi(UP|s), the direction an instruction UP takes.",
    choices=("up", "down"),
)
def _orange_after_a_negative_score():
    world = paper_world("3x3")
    step = Learner(world).evaluate(world.state(2, 0), Action.UP, -1.0)
    return "down" if step.weights[Feature.ORANGE] < 0 else "up"


@register("ex-learn-replay", tolerance=1e-3, hint="the batch draws N of |B| entries without replacement.")
def _chance_of_a_replay():
    return LearnerConfig().instruction_batch / 151


# -- ex-learn-code: write the gradient and the instruction update yourself ---------------------------


def _random_world(rng: np.random.Generator, k: int):
    if k % 2:
        w = random_world(rng, int(rng.integers(2, 6)))
        return w, f"a random stochastic world of {w.n_states} states"
    w = random_grid(rng)
    return w, f"a random {w.rows}x{w.cols} grid"


def _random_config(rng: np.random.Generator, **more) -> LearnerConfig:
    beta, gamma = round(float(rng.uniform(0.5, 5.0)), 2), round(float(rng.uniform(0.5, 0.95)), 2)
    return LearnerConfig(beta=beta, gamma=gamma, iterations=int(rng.integers(2, 9)), **more)


def _describe(config: LearnerConfig) -> str:
    k = config.iterations
    return f"beta = {config.beta}, gamma = {config.gamma}, {k} sweep{'s' * (k != 1)}"


GRAD_OUTPUTS = (
    Output(
        "grad",
        ("state", "action", "feature"),
        "track dV/dw (S, F) through the sweeps next to V: dV_0 = 0, dQ = T @ dV, "
        "dlogpi = beta (dQ - sum_b pi dQ), dV = phi + gamma sum_a (pi dlogpi Q + pi dQ).",
    ),
)


@lru_cache(maxsize=4)
def grad_cases(n: int = 6, seed: int = 0) -> tuple[Case, ...]:
    """The chapter's corridor at w = 0 with two sweeps, then random worlds, weights and settings.

    args (w (F,), phi (S, F), T (S, A, S), config); expected ``grad`` (S, A, F), the gradient of
    normlab's log pi (autograd through :func:`~normlab.core.planning.soft_value_iteration`).
    """
    corridor = GridWorld(CORRIDOR, name="corridor")
    specs = [(corridor, "the chapter's corridor at w = 0", np.zeros(corridor.n_features), LearnerConfig(iterations=2))]
    rng = np.random.default_rng(seed)
    for k in range(n - 1):
        world, kind = _random_world(rng, k)
        specs.append(
            (world, f"{kind}, random w", np.round(rng.normal(scale=0.5, size=world.n_features), 3), _random_config(rng))
        )
    cases = []
    for world, kind, w, config in specs:
        args = (w, world.features_np, world.transitions_np, config)
        cases.append(Case(f"{kind}, {_describe(config)}", args, {"grad": _autograd_grad(world, w, config)}))
    return tuple(cases)


def _autograd_grad(world, w: np.ndarray, config: LearnerConfig) -> np.ndarray:
    def log_policy(weights):
        return soft_value_iteration(world, weights, config.beta, config.gamma, config.iterations).log_policy

    with (
        warnings.catch_warnings()
    ):  # torch's forward mode loads its decompositions with the deprecated torch.jit.script
        warnings.simplefilter("ignore", DeprecationWarning)
        jac = torch.autograd.functional.jacobian(log_policy, torch.tensor(w), vectorize=True, strategy="forward-mode")
    return jac.numpy()


def _grad(w, phi, trans, config, *, sign=1.0, scale=True, centre=True, dv0=False, dpi=True, dr=True):
    """d log pi / dw (S, A, F) by forward differentiation of Algorithm 1, with one thing done wrong (the keywords)."""
    beta, gamma = config.beta, config.gamma
    b = beta if scale else 1.0
    r = phi @ w
    v, dv = r, (phi.copy() if dv0 else np.zeros_like(phi))
    for _ in range(config.iterations):
        q, dq = trans @ v, trans @ dv
        z = beta * (q - q.max(-1, keepdims=True))
        pi = np.exp(z) / np.exp(z).sum(-1, keepdims=True)
        dlog = b * (dq - ((pi[..., None] * dq).sum(1, keepdims=True) if centre else 0.0))
        v = r + gamma * (pi * q).sum(-1)
        dv = (phi if dr else 0.0) + gamma * (
            ((pi[..., None] * dlog * q[..., None]) if dpi else 0.0) + pi[..., None] * dq
        ).sum(1)
    return {"grad": sign * dlog}


def _grad_mistake(hint: str, **wrong) -> Mistake:
    return Mistake(hint, lambda w, phi, trans, config: _grad(w, phi, trans, config, **wrong))


GRAD_MISTAKES = (
    _grad_mistake(
        "your gradient has the wrong sign: that is the gradient of the loss -log pi; the exercise asks for "
        "grad log pi (the direction an instruction steps in).",
        sign=-1.0,
    ),
    _grad_mistake(
        "off by a factor of beta: the derivative of log softmax(beta Q) is beta (dQ(s, a) - sum_b pi(b|s) dQ(s, b)).",
        scale=False,
    ),
    _grad_mistake(
        "you forgot the softmax's normaliser: d log pi(a|s) = beta (dQ(s, a) - sum_b pi(b|s) dQ(s, b)), "
        "not beta dQ(s, a).",
        centre=False,
    ),
    _grad_mistake(
        "you differentiated through V_0 = R: normlab (as the authors' scripts) holds V_0 constant, dV_0 = 0 "
        "(chapter 3, 'Gradients through the planner').",
        dv0=True,
    ),
    _grad_mistake(
        "dV has two terms, gamma sum_a (dpi(a|s) Q(s, a) + pi(a|s) dQ(s, a)) with dpi = pi dlogpi; "
        "you dropped the first.",
        dpi=False,
    ),
    _grad_mistake("dV(s) starts with the reward's own gradient, dR(s)/dw = phi(s).", dr=False),
)


def _unpack_array(name: str, what: str):
    def unpack(got) -> dict:
        if isinstance(got, (tuple, dict)) or callable(got):
            raise WrongReturn(f"one array, {what} (got {type(got).__name__})")
        return {name: got}

    return unpack


def grad_log_policy_verdict(fn, cases: int = 6, seed: int = 0) -> str:
    """How the reader's ``fn(w, phi, T, config) -> (S, A, F)`` gradient of log pi compares with normlab's."""
    unpack = _unpack_array("grad", "grad[s, a] = d log pi(a|s) / dw, of shape (S, A, F)")
    return function_verdict("check_grad_log_policy", fn, grad_cases(cases, seed), GRAD_OUTPUTS, unpack, GRAD_MISTAKES)


def check_grad_log_policy(fn, cases: int = 6, seed: int = 0) -> None:
    """Print :func:`grad_log_policy_verdict` (exercise ex-learn-code; returns None)."""
    print(grad_log_policy_verdict(fn, cases, seed))


UPDATE_OUTPUTS = (
    Output(
        "w",
        ("feature",),
        "K = config.instruction_steps times: replan, then w = w + alpha * (the mean over the batch of "
        "grad log pi(a|s)). If check_grad_log_policy says correct, look at the steps.",
    ),
)


@lru_cache(maxsize=4)
def update_cases(n: int = 5, seed: int = 1) -> tuple[Case, ...]:
    """Random worlds, weights, batches (N = 2..5 pairs, repeats allowed) and settings (alpha 0.05, K = 2..4).

    args (w (F,), states (N,), actions (N,), phi, T, config); expected ``w`` (F,), normlab's
    instruction update: K steps of autograd on :func:`~normlab.core.learning.instruction_nll`.
    """
    rng = np.random.default_rng(seed)
    cases = []
    for k in range(n):
        world, kind = _random_world(rng, k)
        config = _random_config(rng, learning_rate=0.05, instruction_steps=int(rng.integers(2, 5)))
        size = int(rng.integers(2, 6))
        states = rng.integers(0, world.n_states, size=size)
        actions = rng.integers(0, world.n_actions, size=size)
        w = np.round(rng.normal(scale=0.5, size=world.n_features), 3)
        expected = {"w": _autograd_update(world, w, states, actions, config)}
        where = f"{kind}, random w, a batch of {size} pairs, {_describe(config)}, alpha = 0.05, K = {config.instruction_steps}"
        cases.append(Case(where, (w, states, actions, world.features_np, world.transitions_np, config), expected))
    return tuple(cases)


def _autograd_update(world, w0: np.ndarray, states, actions, config: LearnerConfig) -> np.ndarray:
    w = torch.tensor(w0, requires_grad=True)
    for _ in range(config.instruction_steps):
        plan = soft_value_iteration(world, w, config.beta, config.gamma, config.iterations)
        (grad,) = torch.autograd.grad(instruction_nll(plan.log_policy, states, actions), w)
        with torch.no_grad():
            w -= config.learning_rate * grad
    return w.detach().numpy().copy()


def _update(w, states, actions, phi, trans, config, *, sign=1.0, mean=True, steps=None, replan=True):
    """The instruction update in numpy with one thing done wrong (the keywords)."""
    w = np.array(w, dtype=np.float64)
    g = None
    for _ in range(config.instruction_steps if steps is None else steps):
        if g is None or replan:
            g = _grad(w, phi, trans, config)["grad"][states, actions]
            g = g.mean(0) if mean else g.sum(0)
        w = w + sign * config.learning_rate * g
    return {"w": w}


def _update_mistake(hint: str, **wrong) -> Mistake:
    return Mistake(hint, lambda w, s, a, phi, trans, config: _update(w, s, a, phi, trans, config, **wrong))


UPDATE_MISTAKES = (
    _update_mistake(
        "your steps go down the likelihood: an instruction climbs log pi, w <- w + alpha grad log pi "
        "(the same as w <- w - alpha grad(-log pi)).",
        sign=-1.0,
    ),
    _update_mistake("you summed over the batch: the update averages, (1/N) sum over the N pairs.", mean=False),
    _update_mistake("you took one step: an instruction takes K = config.instruction_steps steps.", steps=1),
    _update_mistake(
        "you computed the gradient once: replan (compute the gradient at the new w) before every step.", replan=False
    ),
)


def instruction_update_verdict(fn, cases: int = 5, seed: int = 1) -> str:
    """How the reader's ``fn(w, states, actions, phi, T, config) -> w (F,)`` compares with normlab's update."""
    unpack = _unpack_array("w", "the new weights w, of shape (F,)")
    return function_verdict(
        "check_instruction_update", fn, update_cases(cases, seed), UPDATE_OUTPUTS, unpack, UPDATE_MISTAKES
    )


def check_instruction_update(fn, cases: int = 5, seed: int = 1) -> None:
    """Print :func:`instruction_update_verdict` (exercise ex-learn-code; returns None)."""
    print(instruction_update_verdict(fn, cases, seed))
