"""When feedback no longer moves the robot: the definition of a stall, written once.

The robot always takes its *own* proposal (:mod:`normlab.core.episode`), so if its proposal
there leaves it on its cell (STAY, or a wall bump) and the feedback barely changes pi(.|s),
it stands there until the episode's step limit, whatever the teacher says (chapter 8, "Why
instruction stalls on the 6x6"). :func:`find_stall` says whether that is happening now:

- the last ``min_steps`` (:data:`STALL_STEPS`) or more steps of the episode all left the
  robot on the same cell ``s`` (``next_state == state``), and
- every one of them moved pi(.|s) by less than :data:`STALL_TOLERANCE` (max abs over the
  actions, between the policy the step was proposed from and the one after it), and
- the feedback is not slowly overturning its move. Over that run of still steps the margin of
  its own move a, ``gap_t = pi_t(a|s) - max_{b != a allowed} pi_t(b|s)`` (from the ``policies``
  rows), may be closing: ``gap_now < gap_start``, at an average rate ``(gap_start - gap_now) /
  steps`` per step. The rate ``r`` is that average, or the last step's closing if smaller (a gap
  that closed early in the run and no longer does, as on the orange column once the instructions
  have done what they can, is not closing now). If ``gap_now / r`` is at most the steps left in
  the episode, the robot is *escaping*, not stuck (:attr:`Stall.escaping`): at this rate its move changes in about
  :attr:`Stall.steps_to_flip` steps (a linear estimate; ratings that keep pushing usually do it
  sooner, as the gap shrinks faster once the rival catches up). Chapter 9's item 1 (the blue
  corner, rated -1) is such a slow escape; chapter 8's orange column (aliasing) is a stall.

The reason (:attr:`Stall.reason`) says why the feedback cannot help:

- ``"aliasing"``: the moves the feedback is about enter cells with the *same* feature vector
  as the robot's own move, so the reward w.phi cannot tell them apart (Sec. III-B: "distinct
  transition tuples (s, a, s') that map to the same point in feature space"). That is the
  case when every allowed move from ``s`` enters such a cell, or when every action the
  teacher instructed in the stall does.
- ``"flat"``: the moves differ in features, but the policy still barely moves (small
  feedback, or ratings that only push pi(.|s) towards other moves that are not yet ahead).

When stuck, either way the way on is to end the episode or start from another cell
(:meth:`normlab.teach.session.TeachingSession.end_episode`). The JavaScript twin
(``js/src/core/stall.js``) mirrors this module line for line.

Shape letters: ``S`` states, ``A`` actions, ``F`` features, ``T`` steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..base.checks import check_int
from .worlds import FEATURE_NAMES, Action, World, check_world

__all__ = [
    "STALL_STEPS",
    "STALL_TOLERANCE",
    "STALL_REASONS",
    "check_steps_left",
    "move_gap",
    "Stall",
    "NOT_STUCK",
    "find_stall",
    "feature_name",
    "stall_message",
]

#: The fewest steps on one cell, each moving pi there by under :data:`STALL_TOLERANCE`, that make a stall.
STALL_STEPS = 3
#: How little a step must move pi(.|s) (max abs over actions) to count as not moving it.
STALL_TOLERANCE = 1e-3
#: Why a robot is stuck: the feedback's moves look alike to the reward, or the policy is just flat.
STALL_REASONS: tuple[str, ...] = ("aliasing", "flat")


@dataclass(frozen=True)
class Stall:
    """Whether the robot is stuck now (or slowly escaping), and why.

    The fields after ``stuck`` describe the run of still, flat steps; they are filled when the
    robot is stuck *or* escaping (:attr:`standing`), and hold their defaults otherwise.

    Attributes:
        stuck: True if the last ``steps`` steps left it on ``cell``, barely moved pi there, and the
            feedback is not overturning its move within the steps left.
        cell: the state it stands on (-1 when neither stuck nor escaping).
        steps: how many steps in a row it has stood there with pi(.|cell) barely moving (0 otherwise).
        max_change: the largest change of pi(.|cell) (max abs over actions) over those steps (NaN otherwise).
        reason: ``"aliasing"`` or ``"flat"`` (see the module docstring); ``""`` otherwise.
        feature: the feature name of the cell its own move enters (its colour on the paper worlds; ``""`` otherwise).
        aliased_actions: the allowed actions whose next cell has the same features as its own move's (sorted).
        action: the action it keeps proposing (-1 otherwise).
        escaping: True if it stands still but the gap of its move is closing fast enough (then ``stuck`` is False).
        rival: the other allowed action with the largest pi(.|cell) now, the one closing in (-1 if none).
        gap: pi(action|cell) - pi(rival|cell) now (NaN if no rival).
        rate: how much the gap closes per step: the run's average, or the last step's if smaller (> 0 when
            closing; NaN if no rival).
        steps_to_flip: when escaping, about how many more steps at ``rate`` until its move changes
            (``ceil(gap / rate)``, at least 1); -1 otherwise.
    """

    stuck: bool
    cell: int = -1
    steps: int = 0
    max_change: float = float("nan")
    reason: str = ""
    feature: str = ""
    aliased_actions: tuple[int, ...] = ()
    action: int = -1
    escaping: bool = False
    rival: int = -1
    gap: float = float("nan")
    rate: float = float("nan")
    steps_to_flip: int = -1

    @property
    def standing(self) -> bool:
        """True if it stands still with pi barely moving: stuck, or escaping slowly."""
        return self.stuck or self.escaping


#: The answer when the robot is not stuck.
NOT_STUCK = Stall(False)


def check_steps_left(steps_left) -> int | None:
    """``steps_left`` as an int >= 0, or None (no step limit)."""
    return None if steps_left is None else check_int(steps_left, "steps_left", 0)


def move_gap(row: np.ndarray, allowed: np.ndarray, action: int) -> tuple[float, int]:
    """The margin of ``action`` in a policy row: (pi(action) - max over the other allowed b of pi(b), that b).

    ``row``: (A,) pi(.|s); ``allowed``: the allowed actions (sorted), ties to the lowest index.
    (NaN, -1) when no other action is allowed.
    """
    others = [int(b) for b in allowed if b != action]
    if not others:
        return float("nan"), -1
    b = max(others, key=lambda o: (row[o], -o))
    return float(row[action] - row[b]), b


def feature_name(world: World, state: int) -> str:
    """The name of the largest feature of ``state``: its colour on the paper worlds, else ``"feature i"``."""
    f = int(world.state_features[state])
    return FEATURE_NAMES[f] if world.n_features <= len(FEATURE_NAMES) else f"feature {f}"


def find_stall(
    world: World,
    states,
    next_states,
    proposed,
    taught,
    policies,
    min_steps: int = STALL_STEPS,
    tolerance: float = STALL_TOLERANCE,
    steps_left: int | None = None,
) -> Stall:
    """Whether the robot is stuck (or slowly escaping) after the steps of its current episode, and why.

    Args:
        world: the world it is taught on (deterministic).
        states: (T,) where it stood at each step of the current episode (oldest first).
        next_states: (T,) where each step took it.
        proposed: (T,) the action it proposed (and took) at each step.
        taught: (T,) the instructed action at each step, -1 where the step was no instruction.
        policies: (T + 1, A) pi(.|states[t]) before step t, and (last row) pi(.|states[-1]) now.
        min_steps: the fewest steps that make a stall (>= 1).
        tolerance: the largest change of pi(.|s) (max abs) a step may make and still count.
        steps_left: how many steps the episode has left (``max_steps - t``, >= 0); None: no limit.

    Returns:
        a :class:`Stall` (:data:`NOT_STUCK` unless stuck or escaping).
    """
    check_world(world)
    min_steps = check_int(min_steps, "min_steps", 1)
    steps_left = check_steps_left(steps_left)
    states = np.asarray(states, dtype=np.int64).reshape(-1)
    next_states = np.asarray(next_states, dtype=np.int64).reshape(-1)
    proposed = np.asarray(proposed, dtype=np.int64).reshape(-1)
    taught = np.asarray(taught, dtype=np.int64).reshape(-1)
    policies = np.asarray(policies, dtype=np.float64)
    T = states.shape[0]
    if not (next_states.shape[0] == proposed.shape[0] == taught.shape[0] == T):
        raise ValueError(
            f"states, next_states, proposed and taught must have one entry per step, got lengths "
            f"{T}, {next_states.shape[0]}, {proposed.shape[0]}, {taught.shape[0]}"
        )
    if policies.shape != (T + 1, world.n_actions):
        raise ValueError(f"policies must have shape (T + 1, A) = {(T + 1, world.n_actions)}, got {policies.shape}")
    if T < min_steps:
        return NOT_STUCK
    s = int(states[-1])
    n, largest = 0, 0.0
    for t in range(T - 1, -1, -1):  # the run of still, flat steps that ends now
        change = float(np.max(np.abs(policies[t + 1] - policies[t])))
        if states[t] != s or next_states[t] != s or not change < tolerance:
            break
        n, largest = n + 1, max(largest, change)
    if n < min_steps:
        return NOT_STUCK
    a = int(proposed[-1])
    phi = world.features_np
    nxt, mask = world.next_states, world.action_mask()
    own = phi[nxt[s, a]]
    allowed = np.flatnonzero(mask[s])
    aliased = tuple(int(b) for b in allowed if np.array_equal(phi[nxt[s, b]], own))
    instructed = {int(b) for b in taught[T - n :] if b >= 0}
    all_alike = len(aliased) == len(allowed)
    reason = "aliasing" if all_alike or (instructed and instructed <= set(aliased)) else "flat"
    start, _ = move_gap(policies[T - n], allowed, a)
    last, _ = move_gap(policies[T - 1], allowed, a)
    gap, rival = move_gap(policies[T], allowed, a)
    rate = min((start - gap) / n, last - gap) if rival >= 0 else float("nan")  # the run's average, or less now
    flip = -1
    if rate > 0 and (steps_left is None or gap / rate <= steps_left):
        flip = max(1, math.ceil(gap / rate))
    escaping = flip > 0
    feature = feature_name(world, int(nxt[s, a]))
    return Stall(not escaping, s, n, largest, reason, feature, aliased, a, escaping, rival, gap, rate, flip)


def _where(world: World, state: int, unit: str) -> str:
    if hasattr(world, "cell"):
        r, c = world.cell(state)
        return f"{unit} (row {r}, col {c})"
    return f"state {state}"


def _names(actions) -> str:
    names = [Action(a).name for a in actions]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def _rate_text(rate: float) -> str:
    """A rate to one significant digit, in fixed notation (as the JS twin's toFixed): 0.0007, 0.001."""
    decimals = max(0, -math.floor(math.log10(rate)))
    text = f"{rate:.{decimals}f}"
    return text[:-1] if decimals > 0 and text.endswith("10") else text  # 0.00096 rounds up to 0.001


def stall_message(world: World, stall: Stall, unit: str = "cell") -> str:
    """The stall in plain words, for a panel's status line ("" when neither stuck nor escaping).

    ``unit``: "cell" or "room". When stuck: where, how little the last steps moved pi, and why
    (:attr:`Stall.reason`); the panel adds its way on (end the episode, start elsewhere). When
    escaping: which gap the feedback closes, how fast, and about when the move changes.
    """
    if stall.escaping:
        own, rival = Action(stall.action).name, Action(stall.rival).name
        s = "" if stall.steps_to_flip == 1 else "s"
        return (
            f"Slowly moving on {_where(world, stall.cell, unit)}, {feature_name(world, stall.cell)}: your feedback "
            f"closes the gap between {own} and {rival} by {_rate_text(stall.rate)} a step; at this rate the "
            f"robot's move changes in about {stall.steps_to_flip} step{s}. Keep going, or end the episode."
        )
    if not stall.stuck:
        return ""
    own = Action(stall.action).name
    head = (
        f"Stuck on {_where(world, stall.cell, unit)}, {feature_name(world, stall.cell)}: the last {stall.steps} "
        f"steps moved \u03c0 here by under {STALL_TOLERANCE:g}."
    )
    if stall.reason == "aliasing":
        allowed = int(world.action_mask()[stall.cell].sum())
        moves = "Every move from here" if len(stall.aliased_actions) == allowed else _names(stall.aliased_actions)
        verb = "enters" if moves.startswith("Every") or len(stall.aliased_actions) == 1 else "all enter"
        article = "an" if stall.feature[:1] in "aeiou" else "a"
        why = (
            f" {moves} {verb} {article} {stall.feature} {unit}, so the reward w\u00b7\u03c6 cannot tell them apart "
            f"(aliasing, chapter 8), and the robot takes its own move ({own})."
        )
    else:
        why = f" The feedback barely changes its policy here, and the robot takes its own move ({own}), which keeps it here."
    return head + why
