"""The book's small explorers (ipywidgets): a state of a grid world (chapter 2) and Algorithm 1's
policy as beta and gamma change (chapter 3).

Each is re-drawn as SVG strings (:mod:`normlab.views.render`) in ``ipywidgets.HTML`` widgets, and
its output carries a twin for the static book page (:class:`~normlab.views.widget_twin.StaticTwin`).
"""

from __future__ import annotations

import ipywidgets as W
import numpy as np

from ..core.metrics import goal_success
from ..core.planning import soft_value_iteration
from ..core.worlds import GridWorld
from .render import grid_svg, state_info_html
from .static import mount_html, world_config
from .widget_twin import StaticTwin

__all__ = ["StateExplorer", "PolicyExplorer", "BETAS", "policy_slider"]


class StateExplorer(StaticTwin, W.VBox):
    """Chapter 2's explorer: a state of a grid world, its cell, features and where each action leads.

    Move the slider (live) or click a cell (on the static page) to pick the state.
    """

    def __init__(self, world: GridWorld, state: int = 0) -> None:
        if not isinstance(world, GridWorld):
            raise TypeError(f"StateExplorer needs a GridWorld, got {type(world).__name__}")
        self.world = world
        s = world.check_state(state)
        self.slider = W.IntSlider(value=s, min=0, max=world.n_states - 1, description="state s")
        self.view = W.HTML()
        self.info = W.HTML()
        self.slider.observe(lambda change: self.show(change["new"]), names="value")
        super().__init__([self.slider, self.view, self.info])
        self.show(s)

    def show(self, state: int) -> None:
        s = self.world.check_state(state)
        self.view.value = grid_svg(self.world, s, None, title=f"{self.world.name}: state {s}", highlight=s)
        self.info.value = state_info_html(self.world, s)

    def static_html(self) -> str:
        return mount_html("state", {"world": world_config(self.world), "state": int(self.slider.value)})


#: The inverse temperatures the policy explorer offers (a log scale).
BETAS: tuple[float, ...] = (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000)


class PolicyExplorer(StaticTwin, W.VBox):
    """Chapter 3's explorer: Algorithm 1's policy (arrows) and V(s) (numbers) under w as beta and gamma change."""

    def __init__(self, world: GridWorld, weights, beta: float = 10.0, gamma: float = 0.9, iterations: int = 50):
        if not isinstance(world, GridWorld):
            raise TypeError(f"PolicyExplorer needs a GridWorld, got {type(world).__name__}")
        self.world = world
        self.weights = np.asarray(weights, dtype=np.float64)
        self.iterations = iterations
        nearest = min(BETAS, key=lambda b: abs(np.log(b / beta)))
        self.beta = W.SelectionSlider(options=list(BETAS), value=nearest, description="beta")
        self.gamma = W.FloatSlider(value=gamma, min=0.0, max=0.99, step=0.01, description="gamma")
        self.view = W.HTML()
        self.info = W.HTML()
        for w in (self.beta, self.gamma):
            w.observe(lambda _change: self.show(), names="value")
        super().__init__([W.HBox([self.beta, self.gamma]), self.view, self.info])
        self.show()

    def show(self) -> None:
        beta, gamma = float(self.beta.value), float(self.gamma.value)
        plan = soft_value_iteration(self.world, self.weights, beta=beta, gamma=gamma, iterations=self.iterations)
        pi = plan.policy.detach().numpy()
        self.view.value = grid_svg(
            self.world,
            policy=pi,
            values=plan.v.detach().numpy(),
            cell=52,
            title=f"policy and V(s), beta = {beta:g}, gamma = {gamma:.2f}",
        )
        start = self.world.start_states[0]
        gs = float(goal_success(pi, self.world))
        self.info.value = (
            f"<p>goal success {gs:.3f}; in the start cell (state {start}) the most likely action has "
            f"&pi; = {pi[start].max():.3f}.</p>"
        )

    def static_html(self) -> str:
        return mount_html(
            "policy",
            {
                "world": world_config(self.world),
                "weights": self.weights.tolist(),
                "beta": float(self.beta.value),
                "gamma": float(self.gamma.value),
                "iterations": int(self.iterations),
            },
        )


def policy_slider(world, weights, beta: float = 10.0, gamma: float = 0.9) -> PolicyExplorer:
    """A beta and gamma explorer of Algorithm 1's policy: a :class:`PolicyExplorer`.

    Live in JupyterLab it is an ipywidgets view; on the static book page its JavaScript twin
    responds the same way. (It was ``normlab.views.plotting.policy_slider``: a widget is not a
    matplotlib picture, so it lives with the widgets.)
    """
    return PolicyExplorer(world, weights, beta=beta, gamma=gamma)
