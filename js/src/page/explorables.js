// The book's small explorables on the static page, through the same core as the panel:
// "state" (chapter 2: a state of a grid world, its features and where each action leads) and
// "policy" (chapter 3: Algorithm 1's policy and values as beta and gamma change).

import { gridSvg } from "../core/render.js";
import { learnerConfig } from "../core/learning.js";
import { goalSuccess } from "../core/metrics.js";
import { plan } from "../core/planning.js";
import { STYLE } from "../core/style.js";
import { worldFromSpec } from "../core/world_specs.js";
import { ACTIONS, FEATURE_NAMES } from "../core/worlds.js";

function el(tag, attrs = {}, html = "") {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  e.innerHTML = html;
  return e;
}

/** Chapter 2: pick a state (slider or click a cell) and see s = r * cols + c, phi(s) and next(s, a). */
export class StateExplorer {
  constructor(root, { world, state = 0 }) {
    this.world = worldFromSpec(world);
    this.root = root;
    root.classList.add("nl-explorer");
    this.slider = el("input", {
      type: "range",
      min: 0,
      max: this.world.nStates - 1,
      step: 1,
      value: state,
      class: "nl-state-slider",
      "aria-label": "state s",
    });
    this.readoutValue = el("output", { class: "nl-state-value" });
    const row = el("div", { class: "nl-row" });
    row.append(el("label", {}, "state s "), this.slider, this.readoutValue);
    this.grid = el("div", { class: "nl-grid-view" });
    this.info = el("div", { class: "nl-state-info" });
    root.append(row, this.grid, this.info);
    this.slider.addEventListener("input", () => this.show(Number(this.slider.value)));
    this.grid.addEventListener("click", (e) => {
      const s = e.target.closest && e.target.closest("[data-state]");
      if (s) this.show(Number(s.dataset.state));
    });
    this.grid.addEventListener("keydown", (e) => {
      const s = e.target.closest && e.target.closest("[data-state]");
      if (s && (e.key === "Enter" || e.key === " ")) {
        e.preventDefault();
        this.show(Number(s.dataset.state));
      }
    });
    this.show(state);
  }

  show(s) {
    const w = this.world,
      A = w.nActions,
      F = w.nFeatures;
    this.slider.value = s;
    this.readoutValue.textContent = String(s);
    this.grid.innerHTML = gridSvg(w, {
      state: s,
      highlight: s,
      clickable: true,
      title: `${w.name}: click a cell`,
    });
    const [r, c] = w.cell(s);
    const phi = Array.from(w.phi.subarray(s * F, (s + 1) * F));
    const f = w.stateFeatures[s];
    const moves = ACTIONS.map((name, a) => {
      const z = w.next[s * A + a];
      const note =
        z === s
          ? name === "stay"
            ? "stays"
            : "wall: stays"
          : `to ${z} (row ${Math.floor(z / w.cols)}, col ${z % w.cols})`;
      const enters = w.violationMask[z] ? ", <b>enters V</b>" : "";
      const reaches = w.goalMask[z] ? ", reaches the goal" : "";
      return `<tr><td>${STYLE.actionArrows[a]} ${name}</td><td>${z}</td><td>${note}${enters}${reaches}</td></tr>`;
    }).join("");
    this.info.innerHTML =
      `<p>s = ${s} = ${r} · ${w.cols} + ${c}: row ${r}, column ${c}; feature ${f} ` +
      `(${FEATURE_NAMES[f] ?? f}); φ(s) = [${phi.join(", ")}]` +
      `${w.goalMask[s] ? "; a goal state" : ""}${w.violationMask[s] ? "; in the violation set V" : ""}.</p>` +
      `<table class="nl-moves"><thead><tr><th>action a</th><th>next(s, ` +
      `a)</th><th></th></tr></thead><tbody>${moves}</tbody></table>`;
    this.root.dataset.state = String(s);
  }
}

const BETAS = [0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50, 100, 200, 500, 1000];

/** Chapter 3: Algorithm 1's policy (arrows) and V (numbers) under a reward w, for chosen beta and gamma. */
export class PolicyExplorer {
  constructor(root, { world, weights, beta = 10, gamma = 0.9, iterations = 50 }) {
    this.world = worldFromSpec(world);
    this.weights = Float64Array.from(weights);
    this.iterations = iterations;
    this.root = root;
    root.classList.add("nl-explorer");
    const bi = BETAS.reduce(
      (best, b, i) =>
        Math.abs(Math.log(b / beta)) < Math.abs(Math.log(BETAS[best] / beta)) ? i : best,
      0,
    );
    this.beta = el("input", {
      type: "range",
      min: 0,
      max: BETAS.length - 1,
      step: 1,
      value: bi,
      class: "nl-beta",
      "aria-label": "beta",
    });
    this.gamma = el("input", {
      type: "range",
      min: 0,
      max: 0.99,
      step: 0.01,
      value: gamma,
      class: "nl-gamma",
      "aria-label": "gamma",
    });
    this.betaOut = el("output", { class: "nl-beta-value" });
    this.gammaOut = el("output", { class: "nl-gamma-value" });
    const row = el("div", { class: "nl-row" });
    row.append(
      el("label", {}, "β (inverse temperature) "),
      this.beta,
      this.betaOut,
      el("label", {}, " γ (discount) "),
      this.gamma,
      this.gammaOut,
    );
    this.grid = el("div", { class: "nl-grid-view" });
    this.info = el("p", { class: "nl-policy-info" });
    root.append(row, this.grid, this.info);
    for (const s of [this.beta, this.gamma]) s.addEventListener("input", () => this.show());
    this.show();
  }

  show() {
    const beta = BETAS[Number(this.beta.value)],
      gamma = Number(this.gamma.value);
    this.betaOut.textContent = String(beta);
    this.gammaOut.textContent = gamma.toFixed(2);
    const out = plan(
      this.world,
      this.weights,
      learnerConfig({ beta, gamma, iterations: this.iterations }),
    );
    this.grid.innerHTML = gridSvg(this.world, {
      policy: out.policy,
      values: out.v,
      cell: 52,
      title: `policy and V(s), β = ${beta}, γ = ${gamma.toFixed(2)}`,
    });
    const gs = goalSuccess(out.policy, this.world);
    const A = this.world.nActions;
    const start = this.world.startStates[0];
    const maxPi = Math.max(...out.policy.subarray(start * A, (start + 1) * A));
    this.info.textContent =
      `goal success ${gs.toFixed(3)}; in the start cell (state ${start}) ` +
      `the most likely action has π = ${maxPi.toFixed(3)}.`;
    Object.assign(this.root.dataset, {
      beta: String(beta),
      gamma: gamma.toFixed(2),
      goalSuccess: gs.toFixed(3),
    });
  }
}
