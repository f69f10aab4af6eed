"""Figure 2 as the reference of a class study: which condition a session compares with, and the mixtures' curves.

Each session is placed against the automated teachers of Figure 2 (``results/fig2``): a
6x6 session with V = {3} on the cells is compared with the "6x6" condition; one taught on the rooms,
or on the 3x3 itself, with the "3x3" condition (both on the taught world's metrics). The mixtures
are read from ``mean_curves.csv`` at the session's *own* number of steps T (final = value at T, mean
= mean over steps 0..T; a curve shorter than T is padded with its last value), since a person
teaches far fewer than Figure 2's 20 episodes. Other worlds or contexts get no reference.

Shape letters: ``T`` steps.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..core.worlds import paper_world
from ..run.experiments import PAPER_MIXTURES as MIXTURES  # Figure 2's mixtures: the trade-off's reference points

if TYPE_CHECKING:
    from ..teach.session import TeachingSession

__all__ = ["MIXTURES", "DEFAULT_FIGURE2", "figure2_condition", "Figure2Reference"]

#: Where ``normlab reproduce --out results/fig2`` writes Figure 2 in a checkout of the repository.
DEFAULT_FIGURE2 = Path(__file__).resolve().parents[2] / "results" / "fig2"


def figure2_condition(session: TeachingSession) -> str | None:
    """The Figure 2 condition a session compares with: "6x6", "3x3" or None (other world or context)."""
    ground = session.ground
    six, three = paper_world("6x6"), paper_world("3x3")

    def same(world, ref) -> bool:
        return (
            getattr(world, "feature_map", None) is not None
            and np.array_equal(world.feature_map, ref.feature_map)
            and tuple(world.goal_features) == ref.goal_features
            and tuple(world.start_features) == ref.start_features
            and tuple(world.violating_features) == (3,)
        )

    if session.abstraction is None:
        return "6x6" if same(ground, six) else "3x3" if same(ground, three) else None
    return "3x3" if same(ground, six) and same(session.world, three) else None


@dataclass(frozen=True)
class Figure2Reference:
    """Figure 2's seed-mean curves (from ``mean_curves.csv``) and the learner settings they used.

    Attributes:
        curves: (world, teacher label) -> (goal success (T+1,), violations (T+1,)) on the taught world.
        settings: the LearnerConfig of the run, or None if ``config.json`` is missing.
        max_steps: the run's episode step limit.
        source: the folder read.
    """

    curves: dict = field(repr=False)
    settings: object
    max_steps: int
    source: str

    @classmethod
    def load(cls, folder) -> Figure2Reference:
        folder = Path(folder)
        path = folder / "mean_curves.csv"
        if not path.is_file():
            raise ValueError(f"no Figure 2 curves at {str(path)!r} (write them with normlab reproduce)")
        rows: dict = {}
        try:
            with open(path, newline="", encoding="utf-8") as fh:
                for r in csv.DictReader(fh):
                    rows.setdefault((r["world"], r["teacher"]), []).append(
                        (int(r["step"]), float(r["goal_success"]), float(r["violations"]))
                    )
        except (KeyError, ValueError, TypeError) as e:
            raise ValueError(f"{str(path)!r} is not a Figure 2 mean_curves.csv ({e})") from None
        curves = {}
        for key, vals in rows.items():
            vals.sort()
            curves[key] = (np.array([v[1] for v in vals]), np.array([v[2] for v in vals]))
        settings, max_steps = None, 100
        if (folder / "config.json").is_file():
            from ..run.experiments import load_config

            try:
                cfg = load_config(folder / "config.json")
                settings, max_steps = cfg.learner_config(), cfg.max_steps
                if cfg.preset != "paper":
                    settings = None  # the scripts' violation metric: not the sessions' one
            except (TypeError, ValueError) as e:
                raise ValueError(f"{str(folder / 'config.json')!r} is not a Figure 2 config ({e})") from None
        return cls(curves, settings, int(max_steps), str(folder))

    def at(self, condition: str, p_instruct: float, n_steps: int) -> dict | None:
        """Mixture ``p_instruct`` of ``condition`` after ``n_steps`` steps (None if not in the file)."""
        key = (condition, f"{p_instruct:g}")
        if key not in self.curves:
            return None
        gs, pv = self.curves[key]
        idx = np.minimum(np.arange(n_steps + 1), len(gs) - 1)  # padded with the last value
        return {
            "final_goal_success": float(gs[idx[-1]]),
            "final_violations": float(pv[idx[-1]]),
            "mean_goal_success": float(gs[idx].mean()),
            "mean_violations": float(pv[idx].mean()),
            "instructions": float(p_instruct * n_steps),
        }
