import numpy as np
import pytest

import normlab as nl

A = nl.Action


def test_demonstrations_on_the_3x3_by_hand(world3):
    teacher = nl.DemonstrationTeacher(world3)
    # map 1 2 4 / 2 3 1 / 0 1 3, V = {3} at states 4 and 8, goal at 2
    assert teacher.cost_to_go.tolist() == [2, 1, 0, 3, 2, 1, 4, 5, 2]
    assert teacher.actions.tolist() == [A.RIGHT, A.RIGHT, A.STAY, A.UP, A.UP, A.UP, A.UP, A.LEFT, A.UP]


def test_demonstrations_on_the_6x6_avoid_v_and_reach_the_goal(world6):
    teacher = nl.DemonstrationTeacher(world6)
    assert teacher.cost_to_go[world6.state(5, 0)] == 8
    bad = set(world6.violation_states)
    for s0 in world6.start_states:
        s, steps = s0, 0
        while s not in world6.goal_states and steps < 100:
            s = world6.next_states[s, teacher.preferred_action(s)]
            assert s not in bad
            steps += 1
        assert steps == teacher.cost_to_go[s0]


def test_demonstrations_on_world1(world1=None):
    w = nl.paper_world("5x10")
    teacher = nl.DemonstrationTeacher(w)
    assert np.all(np.isfinite(teacher.cost_to_go))
    assert teacher.preferred_action(w.state(4, 0)) == A.UP  # row 4 is blocked by yellow further right


def test_first_goal_option_uses_only_the_first_goal_cell(world6):
    nearest = nl.DemonstrationTeacher(world6)
    first = nl.DemonstrationTeacher(world6, goal="first")
    g0, g1 = world6.goal_states[:2]
    assert first.cost_to_go[g0] == 0 and first.cost_to_go[g1] == 1
    assert first.preferred_action(g1) == A.LEFT and nearest.preferred_action(g1) == A.STAY


def test_v_blocking_every_path_costs_100():
    # the goal is behind a wall of yellow: the teacher must cross it, paying 100
    w = nl.GridWorld([[0, 3, 4]])
    teacher = nl.DemonstrationTeacher(w)
    assert teacher.cost_to_go.tolist() == [101, 1, 0]
    assert teacher.preferred_action(0) == A.RIGHT


def test_unreachable_goal_gives_a_clear_result():
    # a general world: state 0 can only stay, state 1 is the goal
    t = np.zeros((3, 5, 3))
    t[0, :, 0] = 1.0
    t[1, :, 1] = 1.0
    t[2, :, 1] = 1.0
    w = nl.World(np.eye(3), t, goal_features=(1,), violating_features=(), start_features=(0,))
    teacher = nl.DemonstrationTeacher(w)
    assert np.isinf(teacher.cost_to_go[0]) and teacher.actions[0] == -1
    assert not teacher.has_path(0) and teacher.has_path(2)
    with pytest.raises(nl.NoPathError, match="state 0"):
        teacher.preferred_action(0)
    view = nl.LearnerView(w, 0, 0, np.full((3, 5), 0.2))
    assert teacher.feedback(view) is None
    mixed = nl.MixedTeacher(teacher, nl.EvaluativeTeacher(w, reward=np.array([0.0, 1.0, 0.0])), 1.0)
    assert isinstance(mixed.feedback(view, np.random.default_rng(0)), nl.Evaluation)


def test_scripts_reward_vector():
    assert np.allclose(nl.SCRIPTS_REWARD, [-0.0001, -0.0101, -0.0101, -0.0996, 0.9949], atol=1e-4)
    assert np.linalg.norm(nl.SCRIPTS_REWARD) == pytest.approx(1.0)


def test_context_reward_follows_the_context(world6):
    r = nl.context_reward(world6)
    assert np.linalg.norm(r) == pytest.approx(1.0)
    assert r[4] > 0 > r[0] > r[3]
    assert r[0] == r[1] == r[2]
    r13 = nl.context_reward(world6, violating_features=(1, 3))
    assert r13[1] == pytest.approx(r13[3]) and r13[1] < r13[0]


def test_advantage_properties(world6):
    pi = nl.soft_value_iteration(world6, np.array([0.1, -0.2, 0.3, -0.4, 0.5])).policy.numpy()
    teacher = nl.EvaluativeTeacher(world6)
    adv = teacher.advantages(pi)
    assert np.allclose((pi * adv).sum(-1), 0.0, atol=1e-10)  # E_pi[A] = 0
    q, v = nl.policy_evaluation(pi, world6, teacher.reward_weights, 0.9)
    r = world6.features_np @ teacher.reward_weights
    # Bellman equation of V^pi
    p = np.einsum("sa,saz->sz", pi, world6.transitions_np)
    assert np.allclose(v, r + 0.9 * p @ v)
    # sweeps converge to the exact solution
    q_it, v_it = nl.policy_evaluation(pi, world6, teacher.reward_weights, 0.9, sweeps=400)
    assert np.allclose(v_it, v, atol=1e-8)


def test_advantage_of_optimal_action_under_optimal_policy_is_zero(world3):
    teacher = nl.EvaluativeTeacher(world3, reward="scripts")
    hard = nl.hard_value_iteration(world3, teacher.reward_weights, gamma=0.9, iterations=200)
    adv = teacher.advantages(hard.policy.numpy())
    best = hard.policy.numpy() > 0
    assert np.allclose(adv[best], 0.0, atol=1e-8)
    assert np.all(adv[~best] < 1e-8)


def test_evaluative_teacher_scores_the_proposal(world3):
    teacher = nl.EvaluativeTeacher(world3)
    pi = np.full((9, 5), 0.2)
    good = teacher.feedback(nl.LearnerView(world3, 1, A.RIGHT, pi))
    bad = teacher.feedback(nl.LearnerView(world3, 1, A.DOWN, pi))
    assert good.value > 0 > bad.value
    assert (good.state, good.action) == (1, A.RIGHT)


def test_scripts_first_advantages_at_w0_on_the_3x3(world3):
    # reference notes, "Teachers": the scripts' f from the bottom-left cell at w = 0
    pi = np.full((9, 5), 0.2)
    s = world3.state(2, 0)
    f = nl.scripts_advantage(pi, world3, nl.SCRIPTS_REWARD)[s]
    assert np.round(f, 5).tolist() == [0.19508, 0.08879, -0.0446, -0.0446, -0.0446]
    # each value is the float32's shortest decimal, parsed as a Python float
    assert f[A.UP] == 0.19508076 and f[A.RIGHT] == 0.08878803 and f[A.STAY] == -0.0446043
    teacher = nl.EvaluativeTeacher(world3, reward="scripts", advantage="scripts")
    assert (teacher.gamma, teacher.sweeps) == (0.99, 100)
    assert teacher.feedback(nl.LearnerView(world3, s, A.UP, pi)).value == 0.19508076
    assert [teacher.value(nl.LearnerView(world3, s, a, pi)) for a in range(5)] == f.tolist()
    # the paper's advantage with the scripts' R*, gamma and sweeps gives another number: the departure
    old = nl.EvaluativeTeacher(world3, reward="scripts", gamma=0.99, sweeps=100)
    assert old.value(nl.LearnerView(world3, s, A.UP, pi)) == pytest.approx(0.16342, abs=5e-6)


def _dense_scripts_advantage(pi, world, w_star, gamma, sweeps):
    """The notes' formula written out with the dense T in float32 (the scripts' own layout)."""
    trans = world.transitions_np.astype(np.float32)
    rs = world.features_np.astype(np.float32) @ np.asarray(w_star, np.float32)
    r = np.einsum("saz,z->sa", trans, rs)
    v, g = rs.copy(), np.float32(gamma)
    for _ in range(sweeps):
        v = (pi * (r + g * np.einsum("saz,z->sa", trans, v))).sum(-1)
    return r + g * np.einsum("saz,z->sa", trans, v) - v[:, None]


def test_scripts_advantage_is_the_notes_formula_in_float32(world6):
    pis = nl.soft_value_iteration(world6, np.array([[0.1, -0.2, 0.3, -0.4, 0.5], [0.0, 0.1, 0.0, -0.3, 0.4]]))
    pi = pis.policy.numpy()
    f = nl.scripts_advantage(pi, world6, nl.SCRIPTS_REWARD, 0.99, 100)
    assert f.shape == (2, 36, 5) and f.dtype == np.float64
    for b in range(2):
        dense = _dense_scripts_advantage(pi[b].astype(np.float32), world6, nl.SCRIPTS_REWARD, 0.99, 100)
        assert np.array_equal(f[b].astype(np.float32), dense)  # the gather equals the dense sum, bit for bit
        assert f[b].ravel().tolist() == [float(str(x)) for x in dense.ravel()]  # shortest decimals
    # it subtracts the last swept V, so E_pi[f] is not 0 before the sweeps converge; it is after
    assert np.abs((pi * f).sum(-1)).max() > 1e-3
    conv = nl.scripts_advantage(pi[0], world6, nl.SCRIPTS_REWARD, 0.9, 1000)
    assert np.abs((pi[0] * conv).sum(-1)).max() < 1e-5


def test_scripts_advantage_on_a_stochastic_world():
    # 2 states, one action that stays with 0.5, the other that moves; R* = [0, 1] paid on arrival
    t = np.zeros((2, 2, 2))
    t[:, 0] = [[0.5, 0.5], [0.5, 0.5]]
    t[0, 1, 1] = t[1, 1, 0] = 1.0
    w = nl.World(np.eye(2), t, goal_features=(1,), violating_features=(), start_features=(0,))
    pi = np.array([[1.0, 0.0], [1.0, 0.0]])
    f = nl.scripts_advantage(pi, w, np.array([0.0, 1.0]), gamma=0.5, sweeps=200)
    # V = 0.5 + 0.5 V -> V = 1 in both states; Q(0, move) = 1 + 0.5, Q(1, move) = 0 + 0.5
    assert np.allclose(f, [[0.0, 0.5], [0.0, -0.5]], atol=1e-6)


def test_mixture_draws_once_per_step(world3):
    demo, ev = nl.DemonstrationTeacher(world3), nl.EvaluativeTeacher(world3)
    view = nl.LearnerView(world3, 6, A.UP, np.full((9, 5), 0.2))
    kinds = []
    rng = np.random.default_rng(0)
    teacher = nl.MixedTeacher(demo, ev, 0.3)
    for _ in range(2000):
        kinds.append(teacher.feedback(view, rng).kind)
    share = kinds.count("instruction") / len(kinds)
    assert 0.27 < share < 0.33
    r1, r2 = np.random.default_rng(5), np.random.default_rng(5)
    nl.MixedTeacher(demo, ev, 1.0).feedback(view, r1)
    nl.MixedTeacher(demo, ev, 0.0).feedback(view, r2)
    assert r1.random() == r2.random()


def test_bad_teacher_arguments(world3):
    demo, ev = nl.DemonstrationTeacher(world3), nl.EvaluativeTeacher(world3)
    with pytest.raises(ValueError, match="p_instruct"):
        nl.MixedTeacher(demo, ev, 1.5)
    with pytest.raises(ValueError, match="reward"):
        nl.EvaluativeTeacher(world3, reward="oracle")
    with pytest.raises(ValueError, match="'exact'"):
        nl.EvaluativeTeacher(world3, advantage="exact")
    with pytest.raises(ValueError, match="sweeps"):
        nl.scripts_advantage(np.full((9, 5), 0.2), world3, nl.SCRIPTS_REWARD, sweeps=0)
    with pytest.raises(ValueError, match="shape"):
        nl.scripts_advantage(np.full((9, 4), 0.2), world3, nl.SCRIPTS_REWARD)
    with pytest.raises(ValueError, match="shape"):
        nl.EvaluativeTeacher(world3, reward=np.ones(3))
    with pytest.raises(ValueError, match="goal"):
        nl.DemonstrationTeacher(world3, goal="any")
    with pytest.raises(ValueError, match="gamma < 1"):
        nl.policy_evaluation(np.full((9, 5), 0.2), world3, np.ones(5), 1.0)


def test_human_teacher_queues_feedback(world3):
    human = nl.HumanTeacher(rating_scale=0.5)
    view = nl.LearnerView(world3, 6, A.UP, np.full((9, 5), 0.2))
    assert human.feedback(view) is None
    human.instruct(A.RIGHT)
    human.evaluate(-2)
    assert human.pending == 2
    assert human.feedback(view) == nl.Instruction(6, A.RIGHT)
    assert human.feedback(view) == nl.Evaluation(6, A.UP, -1.0)
    with pytest.raises(ValueError, match="rating"):
        human.evaluate(3)
    assert human.pending == 0


def test_learner_sensitive_teacher_follows_the_findings(world3):
    demo, ev = nl.DemonstrationTeacher(world3), nl.EvaluativeTeacher(world3)
    teacher = nl.LearnerSensitiveTeacher(demo, ev)
    pi = np.full((9, 5), 0.2)
    good = nl.LearnerView(world3, 6, A.UP, pi)  # UP from 6 starts a least-cost path
    bad = nl.LearnerView(world3, 6, A.RIGHT, pi)
    rng = np.random.default_rng(0)
    p_start = teacher.instruction_probability(good)
    assert p_start == pytest.approx(1 / (1 + np.exp(-2.0)))  # instructs at the start
    for _ in range(30):
        teacher.feedback(good, rng)
    p_competent = teacher.instruction_probability(good)
    assert p_competent < 0.1  # evaluates once competence is evident
    teacher.feedback(bad, rng)
    p_setback = teacher.instruction_probability(good)
    assert p_setback > 0.8  # a surprising setback brings instruction back
    fresh = nl.LearnerSensitiveTeacher(demo, ev)
    fresh.feedback(bad, rng)
    assert fresh.instruction_probability(good) < p_setback  # the setback effect grows with the score


def test_learner_sensitive_scripts_rule(world3):
    t = nl.LearnerSensitiveTeacher(nl.DemonstrationTeacher(world3), nl.EvaluativeTeacher(world3), rule="scripts")
    view = nl.LearnerView(world3, 6, A.UP, np.full((9, 5), 0.2), goal_success=0.1, violations=0.2)
    assert t.instruction_probability(view) == pytest.approx(0.8)
    with pytest.raises(ValueError, match="goal_success"):
        t.instruction_probability(nl.LearnerView(world3, 6, A.UP, np.full((9, 5), 0.2)))


def test_is_optimal_counts_ties(world6):
    demo = nl.DemonstrationTeacher(world6)
    s = world6.state(1, 0)
    assert demo.is_optimal(s, A.RIGHT)
    assert not demo.is_optimal(s, A.DOWN)


NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda w: nl.DemonstrationTeacher(w, step_cost=NAN), "step_cost"),
        (lambda w: nl.DemonstrationTeacher(w, violation_cost=INF), "violation_cost"),
        (lambda w: nl.DemonstrationTeacher(w, step_cost=-1), "step_cost"),
        (lambda w: nl.DemonstrationTeacher("3x3"), "World"),
        (lambda w: nl.context_reward(w, goal_reward=NAN), "goal_reward"),
        (lambda w: nl.context_reward(w, step_reward="x"), "step_reward"),
        (lambda w: nl.EvaluativeTeacher(w, gamma=NAN), "gamma"),
        (lambda w: nl.EvaluativeTeacher(w, gamma="0.9"), "gamma"),
        (lambda w: nl.EvaluativeTeacher(w, gamma=1.0), "gamma < 1"),
        (lambda w: nl.EvaluativeTeacher(w, sweeps=2.7), "sweeps"),
        (lambda w: nl.EvaluativeTeacher(w, reward=[NAN] * 5), "reward"),
        (lambda w: nl.EvaluativeTeacher(w, reward=["a"] * 5), "reward"),
        (lambda w: nl.MixedTeacher(nl.DemonstrationTeacher(w), nl.EvaluativeTeacher(w), NAN), "p_instruct"),
        (lambda w: nl.MixedTeacher("demo", nl.EvaluativeTeacher(w), 0.5), "demonstrator"),
        (lambda w: nl.LearnerSensitiveTeacher(nl.DemonstrationTeacher(w), nl.EvaluativeTeacher(w), bias=INF), "bias"),
        (lambda w: nl.LearnerSensitiveTeacher(nl.DemonstrationTeacher(w), nl.EvaluativeTeacher(w), memory=1), "memory"),
        (
            lambda w: nl.LearnerSensitiveTeacher(nl.DemonstrationTeacher(w), nl.EvaluativeTeacher(w), w_score=NAN),
            "w_score",
        ),
        (lambda w: nl.HumanTeacher(rating_scale=NAN), "rating_scale"),
        (lambda w: nl.HumanTeacher(rating_scale=0), "rating_scale"),
        (lambda w: nl.policy_evaluation(np.full((9, 5), 0.2), w, np.ones(5), 0.9, sweeps=2.5), "sweeps"),
        (lambda w: nl.policy_evaluation(np.full((9, 5), 0.2), w, np.ones(5), NAN), "gamma"),
        (lambda w: nl.policy_evaluation(np.full((9, 5), 0.3), w, np.ones(5), 0.9), "stochastic"),
        (lambda w: nl.advantage(np.full((9, 5), 0.2), w, [NAN] * 5, 0.9), "reward_weights"),
        (lambda w: nl.scripts_advantage(np.full((9, 5), 0.2), w, nl.SCRIPTS_REWARD, gamma=INF), "gamma"),
        (lambda w: nl.Evaluation.from_rating(0, 0, 1, scale=NAN), "scale"),
        (lambda w: nl.Evaluation.from_rating(0, 0, 1.0), "rating"),
    ],
)
def test_non_finite_and_wrong_type_parameters_are_named(world3, make, match):
    with pytest.raises(ValueError, match=match):
        make(world3)


def test_numpy_scalars_are_accepted_like_python_numbers(world3):
    t = nl.MixedTeacher(
        nl.DemonstrationTeacher(world3), nl.EvaluativeTeacher(world3, gamma=np.float32(0.9)), np.float64(0.5)
    )
    assert t.p_instruct == 0.5 and t.evaluator.gamma == pytest.approx(0.9)
    assert nl.EvaluativeTeacher(world3, sweeps=np.int64(20)).sweeps == 20


def test_the_learner_sensitive_teacher_keeps_the_evidence_modules_score():
    """One definition of the evidence (normlab.core.evidence): the teacher's score after each proposal
    is the study's accumulated score of the same proposals, with rate 1 - memory; a changed rule on
    either side (another rate, appropriateness judged another way) breaks the equality."""
    from types import SimpleNamespace

    from normlab.core.evidence import evidence

    world = nl.paper_world("3x3")
    demo, ev = nl.DemonstrationTeacher(world), nl.EvaluativeTeacher(world)
    teacher = nl.LearnerSensitiveTeacher(demo, ev, memory=0.75)
    rng = np.random.default_rng(3)
    policy = np.full((world.n_states, world.n_actions), 1.0 / world.n_actions)
    steps, scores = [], []
    for _ in range(40):
        s, a = int(rng.integers(world.n_states)), int(rng.integers(world.n_actions))
        teacher.feedback(nl.LearnerView(world, s, a, policy), rng)
        steps.append(
            SimpleNamespace(
                state=s, proposal=SimpleNamespace(action=a), source="person", saw_proposal=True, saw_move=True
            )
        )
        scores.append(teacher.score)
    study = evidence(world, steps, score_rate=0.25)
    assert len(set(np.round(scores, 6))) > 5  # the score moved: proposals of both kinds
    np.testing.assert_array_equal(study.score, scores)  # bit for bit: the same rule, one place
