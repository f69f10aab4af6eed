import numpy as np
import pytest

import normlab as nl
from normlab import episode
from normlab.core.episode import EpisodeRules, EpisodeState, KeyedStreams, SingleStream
from normlab.teach.session import TeachingSession

FAST = nl.LearnerConfig(instruction_steps=10)


def test_rules_of_a_paper_world(world6):
    rules = EpisodeRules.of(world6, max_steps=7, episodes=3)
    assert rules.start_states == world6.start_states == (24, 25, 30, 31)
    assert rules.max_steps == 7 and rules.episodes == 3
    np.testing.assert_array_equal(rules.goal_mask, world6.goal_mask())


def test_begin_draws_a_start_cell_only_between_episodes(world6):
    rules = EpisodeRules.of(world6)
    rng = np.random.default_rng(0)
    es = episode.begin(rules, EpisodeState(), SingleStream(rng))
    assert es.episode == 1 and es.t == 0 and es.state in rules.start_states
    state = rng.bit_generator.state
    assert episode.begin(rules, es, SingleStream(rng)) is es  # mid-episode: no draw
    assert rng.bit_generator.state == state


def test_advance_takes_the_proposal_and_ends_on_goal_or_limit(world3):
    rules = EpisodeRules.of(world3, max_steps=3)
    es = EpisodeState(1, 0, world3.state(2, 0))
    up = episode.advance(rules, es, nl.Action.UP)
    assert up.next_state == world3.state(1, 0) and not up.episode_done and up.after.t == 1
    assert up.after.state == up.next_state
    stay = episode.advance(rules, episode.advance(rules, up.after, nl.Action.STAY).after, nl.Action.STAY)
    assert stay.truncated and not stay.terminated and stay.after.between_episodes
    near = EpisodeState(2, 0, world3.state(0, 1))
    goal = episode.advance(rules, near, nl.Action.RIGHT)
    assert goal.terminated and not goal.truncated and goal.after.state == -1 and goal.after.episode == 2
    # reaching the goal on the last allowed step is a termination, not a truncation
    late = episode.advance(rules, EpisodeState(1, 2, world3.state(0, 1)), nl.Action.RIGHT)
    assert late.terminated and not late.truncated


def test_finished_counts_episodes(world3):
    rules = EpisodeRules.of(world3, episodes=2)
    assert not episode.finished(rules, EpisodeState())
    assert not episode.finished(rules, EpisodeState(2, 1, 4))  # mid-episode
    assert not episode.finished(rules, EpisodeState(1, 5, -1))
    assert episode.finished(rules, EpisodeState(2, 5, -1))
    assert not episode.finished(EpisodeRules.of(world3), EpisodeState(10**6, 5, -1))  # a session never ends


def test_propose_is_the_masked_argmax(world3):
    rules = EpisodeRules.of(world3)
    pi = np.full((9, 5), 0.2)
    pi[0] = [0.6, 0.1, 0.1, 0.1, 0.1]  # UP from the top-left corner is a wall bump
    assert episode.propose(rules, pi, EpisodeState(1, 0, 0)) == nl.Action.RIGHT
    assert episode.propose(rules, pi, EpisodeState(1, 0, 4)) == nl.Action.UP  # a tie: lowest index


def test_keyed_streams_are_the_sessions():
    k = KeyedStreams(7)
    assert k.learner.random() == np.random.default_rng([7, 0]).random()
    assert k.start(3).integers(1000) == np.random.default_rng([7, 1, 3]).integers(1000)
    assert k.teacher(12).random() == np.random.default_rng([7, 2, 12]).random()


def test_bad_rules_and_streams():
    with pytest.raises(TypeError, match="Generator"):
        SingleStream(3)
    stochastic = nl.World(np.eye(2), np.full((2, 1, 2), 0.5), goal_features=(1,), violating_features=(), name="coin")
    with pytest.raises(ValueError, match="deterministic"):
        EpisodeRules.of(stochastic)


@pytest.mark.parametrize("world,p,seed", [("6x6", 0.5, 3), ("3x3", 0.3, 1), ("5x10", 0.7, 2)])
def test_a_session_driven_by_a_teacher_equals_train(world, p, seed):
    """Conformance: one episode semantics, so run_teacher is train with the session's streams."""
    w = nl.paper_world(world)
    cfg = nl.TrainingConfig(episodes=3, max_steps=25)

    def teacher():
        return nl.MixedTeacher(nl.DemonstrationTeacher(w), nl.EvaluativeTeacher(w), p)

    run = nl.train(w, teacher(), KeyedStreams(seed), FAST, cfg)
    session = TeachingSession(world, seed=seed, config=FAST, max_steps=cfg.max_steps)
    session.run_teacher(run.n_steps, teacher=teacher())
    mine = session.as_run()
    for name in (
        "goal_success",
        "violations",
        "weights",
        "kind",
        "value",
        "state",
        "action",
        "taught_action",
        "episode",
    ):
        np.testing.assert_array_equal(getattr(mine, name), getattr(run, name), err_msg=name)
    assert session.episode == cfg.episodes + 1  # the run stopped exactly where the third episode ended
