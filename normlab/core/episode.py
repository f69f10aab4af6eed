"""The step of a teaching episode, written once (the protocol behind Fig. 2; reference notes).

An episode starts on a start cell drawn uniformly (:func:`begin`). At every step the robot
proposes the masked argmax of its policy in its state (:func:`propose`), the teacher gives
feedback on that proposal, the robot learns from it, and then the robot takes *its own*
proposed action, also after being shown another one (:func:`advance`). The episode ends when
the robot enters a goal (``terminated``) or after ``max_steps`` steps (``truncated``); a run
ends after ``episodes`` episodes (:func:`finished`).

Both drivers use these functions and nothing else for the step rules:
:func:`normlab.run.training.train_batch` (many runs, the learning done in batched kernels) and
:class:`normlab.teach.session.TeachingSession` (one run, feedback from a person or a teacher). The
JavaScript twin of the teaching maths (``js/src/core/episode.js``) mirrors this module line for line.

Randomness comes in three draws, each from a stream of a :class:`Streams` object: the start
cell of an episode, the teacher's draw at a step (a mixture's instruct-or-evaluate coin), and
the learner's instruction batches. :class:`SingleStream` feeds all three from one generator
(the order start, teacher, learner within a step; Figure 2's runs); :class:`KeyedStreams`
gives each its own generator keyed by the session seed, so that replaying recorded feedback
reproduces a session whatever the person did.

Shape letters: ``S`` states, ``A`` actions.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..base.checks import ArgumentTypeError, check_int
from ..base.tolerance import close
from .worlds import World, check_world

__all__ = [
    "EpisodeRules",
    "EpisodeState",
    "Advance",
    "begin",
    "propose",
    "advance",
    "finished",
    "end_early",
    "masked_argmax",
    "is_proposal",
    "Streams",
    "SingleStream",
    "KeyedStreams",
    "STREAM_LEARNER",
    "STREAM_START",
    "STREAM_TEACHER",
]

#: Keys of the session's streams: ``default_rng([seed, key, ...])``.
STREAM_LEARNER, STREAM_START, STREAM_TEACHER = 0, 1, 2


def masked_argmax(policy_row: np.ndarray, mask_row: np.ndarray) -> int:
    """The robot's choice: argmax of pi(.|s) after zeroing wall bumps (ties: lowest index).

    policy_row (A,), mask_row (A,) bool. Renormalising does not change the argmax but is
    kept as the scripts do it; a row whose allowed mass is 0 picks the first allowed action.
    """
    p = np.where(mask_row, policy_row, 0.0)
    p = p / p.sum() if p.sum() > 0 else mask_row / mask_row.sum()
    return int(np.argmax(p))


@dataclass(frozen=True)
class EpisodeRules:
    """What an episode is in one world.

    Attributes:
        next_states: (S, A) successor of each (s, a) (deterministic worlds).
        action_mask: (S, A) True where a is not a wall bump (STAY always allowed).
        goal_mask: (S,) True on goal states.
        start_states: the cells an episode may start on (drawn uniformly).
        max_steps: step limit of an episode (Fig. 2: 100).
        episodes: episodes of a run (Fig. 2: 20); None for an open-ended session.
    """

    next_states: np.ndarray = field(repr=False)
    action_mask: np.ndarray = field(repr=False)
    goal_mask: np.ndarray = field(repr=False)
    start_states: tuple[int, ...]
    max_steps: int = 100
    episodes: int | None = None

    @classmethod
    def of(cls, world: World, max_steps: int = 100, episodes: int | None = None) -> EpisodeRules:
        """The rules of ``world`` (deterministic, with start cells)."""
        check_world(world)
        max_steps = check_int(max_steps, "max_steps", 1)
        if episodes is not None:
            episodes = check_int(episodes, "episodes", 1)
        if not world.is_deterministic:
            raise ValueError(f"teaching episodes need a deterministic world; {world.name!r} is stochastic")
        starts = tuple(int(s) for s in world.start_states)
        if not starts:
            raise ValueError(f"{world.name!r} has no start cells (non-goal cells of features {world.start_features})")
        return cls(world.next_states, world.action_mask(), world.goal_mask(), starts, int(max_steps), episodes)


@dataclass(frozen=True)
class EpisodeState:
    """Where a run stands.

    Attributes:
        episode: 1-based episode of the current (or last) step; 0 before the first.
        t: steps taken in that episode.
        state: the robot's state; -1 between episodes (the next :func:`begin` draws a start cell).
    """

    episode: int = 0
    t: int = 0
    state: int = -1

    @property
    def between_episodes(self) -> bool:
        return self.state < 0


@dataclass(frozen=True)
class Advance:
    """The outcome of the robot's move (:func:`advance`).

    Attributes:
        after: the episode state after the move.
        next_state: the state the move led to.
        terminated: the move entered a goal.
        truncated: the episode hit its step limit without reaching a goal.
    """

    after: EpisodeState
    next_state: int
    terminated: bool
    truncated: bool

    @property
    def episode_done(self) -> bool:
        return self.terminated or self.truncated


class Streams:
    """Where the three draws of a step come from (see the module docstring)."""

    learner: np.random.Generator

    def start(self, episode: int) -> np.random.Generator:
        """The generator that draws the start cell of ``episode`` (1-based)."""
        raise NotImplementedError

    def teacher(self, step: int) -> np.random.Generator:
        """The generator an automated teacher draws from at ``step`` (1-based, counted over the run)."""
        raise NotImplementedError


class SingleStream(Streams):
    """One generator for everything: start cells, teacher draws and instruction batches (Fig. 2 runs)."""

    def __init__(self, rng: np.random.Generator) -> None:
        if not isinstance(rng, np.random.Generator):
            raise ArgumentTypeError(f"rng must be a numpy Generator, got {type(rng).__name__}")
        self.learner = rng

    def start(self, episode: int) -> np.random.Generator:
        return self.learner

    def teacher(self, step: int) -> np.random.Generator:
        return self.learner


class KeyedStreams(Streams):
    """Independent streams of one seed: ``default_rng([seed, 0])`` for the learner's batches,
    ``[seed, 1, episode]`` for start cells, ``[seed, 2, step]`` for an automated teacher.
    """

    def __init__(self, seed: int) -> None:
        self.seed = check_int(seed, "seed", 0)
        self.learner = np.random.default_rng([self.seed, STREAM_LEARNER])

    def start(self, episode: int) -> np.random.Generator:
        return np.random.default_rng([self.seed, STREAM_START, int(episode)])

    def teacher(self, step: int) -> np.random.Generator:
        return np.random.default_rng([self.seed, STREAM_TEACHER, int(step)])


def begin(rules: EpisodeRules, es: EpisodeState, streams: Streams) -> EpisodeState:
    """Start the next episode if the last one ended: a start cell drawn uniformly, episode + 1."""
    if es.state >= 0:
        return es
    starts = rules.start_states
    rng = streams.start(es.episode + 1)
    return EpisodeState(es.episode + 1, 0, int(starts[rng.integers(len(starts))]))


def propose(rules: EpisodeRules, policy: np.ndarray, es: EpisodeState) -> int:
    """The robot's proposal in its state: the masked argmax of ``policy`` (S, A) there."""
    return masked_argmax(policy[es.state], rules.action_mask[es.state])


def is_proposal(rules: EpisodeRules, policy: np.ndarray, es: EpisodeState, action: int, tolerance: float) -> bool:
    """Whether ``action`` is the robot's proposal in its state up to ``tolerance`` (replaying a file).

    True for the masked argmax itself, and for an allowed action whose probability is within
    ``tolerance`` of the largest (:func:`normlab.base.tolerance.close`): a near tie that another
    machine's last bits may have broken the other way. ``tolerance`` 0: the argmax only.
    """
    if action == propose(rules, policy, es):
        return True
    if tolerance == 0:
        return False
    row, mask = policy[es.state], rules.action_mask[es.state]
    if not (0 <= action < row.shape[0]) or not mask[action]:
        return False
    return close(row[action], np.where(mask, row, -np.inf).max(), tolerance)


def advance(rules: EpisodeRules, es: EpisodeState, action: int) -> Advance:
    """The robot takes ``action`` (its own proposal); the episode ends on a goal or at the step limit."""
    s_next = int(rules.next_states[es.state, action])
    t = es.t + 1
    terminated = bool(rules.goal_mask[s_next])
    truncated = not terminated and t >= rules.max_steps
    after = EpisodeState(es.episode, t, -1 if terminated or truncated else s_next)
    return Advance(after, s_next, terminated, truncated)


def end_early(rules: EpisodeRules, es: EpisodeState, streams: Streams, start: int | None = None) -> EpisodeState:
    """The teacher ends the episode now (no goal, like a truncated one) and the next one begins.

    It begins on ``start`` if given (the caller checks it is a non-goal state), else on a start
    cell drawn from the start stream of the next episode, as :func:`begin` draws it. No step is
    taken and nothing is learned: only the episode state changes.
    """
    if start is None:
        return begin(rules, EpisodeState(es.episode, es.t, -1), streams)
    return EpisodeState(es.episode + 1, 0, int(start))


def finished(rules: EpisodeRules, es: EpisodeState) -> bool:
    """Whether a run of ``rules.episodes`` episodes is over (never for an open-ended session)."""
    return rules.episodes is not None and es.state < 0 and es.episode >= rules.episodes
