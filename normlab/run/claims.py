"""The paper's five claims about Figure 2, checked against a run's numbers with stated criteria.

Numbered as in ``results/README.md`` and chapter 8 (Sec. V of the paper):

1. Pure evaluation reaches high goal success, even on the 6x6, but commits the most violations.
2. As the share of demonstration rises, violations fall; pure demonstration has the fewest.
3. Pure demonstration dips in goal success before it rises.
4. Goal success is far better under abstraction (the 3x3 rooms).
5. On the rooms, mixtures give the fewest violations and the fastest goal success.

:func:`check_claims` reads a run's ``summary.json`` conditions (what
:meth:`~normlab.run.experiments.ExperimentResult.summary` returns) and gives, per claim, the numbers
it rests on and a verdict from the explicit criteria in each check's docstring: ``"holds"``,
``"holds in part"`` or ``"does not hold"``. The criteria are normlab's reading of the paper's
words, written down so that anyone can disagree with them precisely.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.teacher_specs import mixture_p

__all__ = ["CLAIMS", "ClaimCheck", "check_claims", "TIE"]

#: The paper's words for each claim (Sec. V), by number.
CLAIMS: dict[int, str] = {
    1: "Pure evaluative feedback achieved high goal success even in the more fine-grained 6x6 grids, "
    "but at the expense of committing the highest number of violations.",
    2: "As the proportion of demonstration feedback increased, the violations decreased significantly, "
    "with pure demonstrations resulting in the fewest violations.",
    3: "Pure demonstration feedback results in a period of low goal success immediately prior to high goal success.",
    4: "Goal success is achieved far better under abstraction (the 3x3 grids).",
    5: "Our teaching models with mixed strategies indeed showed the fewest violations and the fastest goal "
    "success (in the abstracted condition).",
}
#: Two violation rates this close count as a tie.
TIE = 0.005


@dataclass(frozen=True)
class ClaimCheck:
    """One claim against one run.

    Attributes:
        number: 1..5.
        claim: the paper's words.
        verdict: ``"holds"``, ``"holds in part"`` or ``"does not hold"``.
        evidence: the numbers the verdict rests on, as short sentences.
    """

    number: int
    claim: str
    verdict: str
    evidence: tuple[str, ...]


def _mixtures(summary: dict, world: str) -> dict[float, dict]:
    """The fixed-mixture conditions of a world, by P(instruct) (other teachers are left out)."""
    out = {}
    for key, s in summary.items():
        w, teacher = key.split("/", 1)
        p = mixture_p(teacher)
        if w == world and p is not None:
            out[p] = s
    return dict(sorted(out.items()))


def _rank(x) -> np.ndarray:
    return np.argsort(np.argsort(np.asarray(x, dtype=np.float64)))


def _claim1(summary, worlds) -> tuple[str, list[str]]:
    """Holds if pure evaluation ends with goal success >= 0.9 and (within TIE) the most violations in every world."""
    ok, lines = [], []
    for world in worlds:
        mix = _mixtures(summary, world)
        pure = mix[0.0]
        most = max(s["final_violations"] for s in mix.values())
        high = pure["final_goal_success"] >= 0.9
        worst = pure["final_violations"] >= most - TIE
        ok.append(high and worst)
        lines.append(
            f"{world}: pure evaluation ends at goal success {pure['final_goal_success']:.3f} with violations "
            f"{pure['final_violations']:.3f} (the most of any mixture: {most:.3f})"
        )
    return ("holds" if all(ok) else "holds in part" if any(ok) else "does not hold"), lines


def _claim2(summary, worlds) -> tuple[str, list[str]]:
    """Holds if, in every world, final violations fall with P(instruct) (Spearman rho <= -0.7) and pure
    demonstration is within TIE of the fewest; "in part" if they fall in every world (rho < 0)."""
    strict, direction, lines = [], [], []
    for world in worlds:
        mix = _mixtures(summary, world)
        ps = list(mix)
        v = [mix[p]["final_violations"] for p in ps]
        rho = float(np.corrcoef(_rank(ps), _rank(v))[0, 1])
        fewest = min(v)
        tied = [p for p, x in zip(ps, v) if x <= fewest + TIE]
        demo_fewest = mix[1.0]["final_violations"] <= fewest + TIE
        strict.append(rho <= -0.7 and demo_fewest)
        direction.append(rho < 0)
        lines.append(
            f"{world}: violations from P = 0 to 1: {', '.join(f'{x:.3f}' for x in v)} (Spearman {rho:+.2f}); "
            f"within {TIE} of the fewest: P in {sorted(tied)}"
        )
    verdict = "holds" if all(strict) else "holds in part" if all(direction) else "does not hold"
    return verdict, lines


def _start_goal_success(world: str) -> float:
    """Goal success at w = 0 (every run's step 0) on a paper world: 0.386 on the 6x6, 0.301 on the 3x3."""
    from ..core.metrics import goal_success
    from ..core.planning import soft_value_iteration
    from ..core.worlds import paper_world

    w = paper_world(world)
    return float(goal_success(soft_value_iteration(w, np.zeros(w.n_features)).policy, w))


def _claim3(summary, worlds) -> tuple[str, list[str]]:
    """Holds in a world if pure demonstration's mean curve falls below its start and then ends at goal
    success >= 0.9 above its lowest point; "in part" where it dips but ends below 0.9."""
    per, lines = [], []
    for world in worlds:
        s = _mixtures(summary, world)[1.0]
        start = s.get("start_goal_success", _start_goal_success(world))
        low, final = s["min_goal_success_after_start"], s["final_goal_success"]
        dips = low < start
        rises = final >= 0.9 and final > low
        per.append("holds" if dips and rises else "holds in part" if dips and final > low else "does not hold")
        lines.append(
            f"{world}: pure demonstration goes from {start:.3f} down to {low:.3f}, then ends at {final:.3f} ({per[-1]})"
        )
    verdict = (
        "holds"
        if all(v == "holds" for v in per)
        else "does not hold"
        if all(v == "does not hold" for v in per)
        else "holds in part"
    )
    return verdict, lines


def _claim4(summary, worlds) -> tuple[str, list[str]]:
    """Holds if the mean final goal success over the mixtures is at least 0.3 higher on the 3x3 than on the 6x6."""
    if not {"3x3", "6x6"} <= set(worlds):
        return "does not hold", ["needs both the 6x6 and the 3x3"]
    means = {
        w: float(np.mean([s["final_goal_success"] for s in _mixtures(summary, w).values()])) for w in ("6x6", "3x3")
    }
    lines = [f"mean final goal success over the mixtures: 6x6 {means['6x6']:.3f}, 3x3 {means['3x3']:.3f}"]
    lifted = [s.get("final_ground_goal_success") for s in _mixtures(summary, "3x3").values()]
    if all(x is not None for x in lifted):
        lines.append(f"the 3x3 weights planned on the 6x6 cells: goal success {min(lifted):.3f} to {max(lifted):.3f}")
    return ("holds" if means["3x3"] - means["6x6"] >= 0.3 else "does not hold"), lines


def _claim5(summary, worlds) -> tuple[str, list[str]]:
    """On the 3x3: holds if some mixture (0 < P < 1) has violations within TIE of the fewest AND reaches goal
    success 0.9 strictly sooner than both pure teachers; "in part" if only one of the two."""
    if "3x3" not in worlds:
        return "does not hold", ["needs the 3x3"]
    mix = _mixtures(summary, "3x3")
    fewest = min(s["final_violations"] for s in mix.values())
    mixed = {p: s for p, s in mix.items() if 0 < p < 1}
    pure = {p: s for p, s in mix.items() if p in (0.0, 1.0)}

    def first(s):
        x = s["first_step_goal_success_0.9"]
        return np.inf if x is None else x

    fewest_ok = any(s["final_violations"] <= fewest + TIE for s in mixed.values())
    fastest_mixed = min(first(s) for s in mixed.values())
    fastest_pure = min(first(s) for s in pure.values())
    faster = fastest_mixed < fastest_pure
    lines = [
        "3x3 final violations: "
        + ", ".join(f"P={p:g} {s['final_violations']:.3f}" for p, s in mix.items())
        + f" (fewest {fewest:.3f})",
        f"first step at goal success 0.9: mixtures from {fastest_mixed:g}, pure teachers from {fastest_pure:g}",
    ]
    verdict = "holds" if fewest_ok and faster else "holds in part" if fewest_ok or faster else "does not hold"
    return verdict, lines


_CHECKS = {1: _claim1, 2: _claim2, 3: _claim3, 4: _claim4, 5: _claim5}


def check_claims(summary: dict, worlds=("6x6", "3x3")) -> list[ClaimCheck]:
    """The five claims against a run's summary conditions (``summary.json``'s ``"conditions"``).

    Args:
        summary: ``{"6x6/0.5": {"final_goal_success": ..., ...}, ...}`` with the seven mixtures.
        worlds: the worlds of the run.
    """
    if not isinstance(summary, dict) or not summary:
        raise ValueError("summary must be the non-empty 'conditions' mapping of a run's summary.json")
    for world in worlds:
        ps = set(_mixtures(summary, world))
        if not {0.0, 1.0} <= ps or len(ps) < 3:
            raise ValueError(f"summary lacks the mixtures of {world!r}: has P(instruct) {sorted(ps)}")
    out = []
    for number, fn in _CHECKS.items():
        verdict, lines = fn(summary, worlds)
        out.append(ClaimCheck(number, CLAIMS[number], verdict, tuple(lines)))
    return out
