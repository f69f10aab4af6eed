import { test } from "node:test";
import assert from "node:assert/strict";
import { blockAbstraction } from "../src/core/abstraction.js";
import {
  gridParts,
  gridSvg,
  linePlotParts,
  linePlotSvg,
  niceTicks,
  tickLabels,
  weightsSvg,
} from "../src/core/render.js";
import { GridWorld, paperWorld } from "../src/core/worlds.js";
import { TOL, vectors } from "./_vectors.js";

const V = vectors("render");
const world = (key) => {
  if (key === "mine") return new GridWorld("0 1 4\n0 3 0\n0 0 2", { name: "mine" });
  if (key === "rooms") return blockAbstraction(paperWorld("6x6"), 2).abstract;
  return paperWorld(key);
};

/**
 * The picture an SVG string draws, as [tag, ...attributes] rows: the mirror of svg_shapes in
 * tools/generate/make_js_vectors.py (shapes in drawing order, a shape's opacity its own or its group's, of
 * the texts only the numbers printed in cells).
 */
function svgShapes(svg, attributes) {
  const out = [];
  const group = [];
  const token = /<(\/?)(svg|g|rect|circle|line|polygon|text)\b([^>]*?)(\/?)>([^<]*)/g;
  for (const [, closing, tag, attrText, selfClosing, text] of svg.matchAll(token)) {
    const a = Object.fromEntries(
      [...attrText.matchAll(/([\w:-]+)="([^"]*)"/g)].map((m) => [m[1], m[2]]),
    );
    if (tag === "g") {
      if (closing) group.pop();
      else if (!selfClosing) group.push(a.opacity ?? null);
      continue;
    }
    if (closing) continue;
    if (tag === "text") {
      if (a["text-anchor"] === "middle") out.push(["value", a.x, a.y, text]);
      continue;
    }
    if (
      ["line", "polygon", "circle"].includes(tag) &&
      !("opacity" in a) &&
      group.length &&
      group.at(-1) !== null
    ) {
      a.opacity = group.at(-1);
    }
    out.push([tag, ...attributes[tag].map((k) => a[k] ?? null)]);
  }
  return out;
}

/** Two attribute values agree: numbers (and lists of them) within TOL, everything else exactly. */
function same(mine, theirs) {
  if (mine === theirs) return true;
  if (mine === null || theirs === null) return false;
  const xs = mine.split(/[\s,]+/),
    ys = theirs.split(/[\s,]+/);
  if (xs.length !== ys.length) return false;
  return xs.every((x, i) => {
    const a = Number(x),
      b = Number(ys[i]);
    return (
      Number.isFinite(a) && Number.isFinite(b) && Math.abs(a - b) <= TOL * Math.max(1, Math.abs(b))
    );
  });
}

test("the grid draws the shapes normlab's grid_svg draws: cells, V, highlight, values, arrows, robot, proposal", () => {
  for (const c of V.cases) {
    const w = world(c.world);
    const svg = gridSvg(w, {
      state: c.state,
      action: c.action,
      policy: Float64Array.from(c.policy),
      values: c.values,
      cell: c.cell,
      highlight: c.highlight,
    });
    const mine = svgShapes(svg, V.attributes);
    const what = `${c.world} (state ${c.state}, action ${c.action}, cell ${c.cell})`;
    assert.equal(mine.length, c.shapes.length, `${what}: number of shapes`);
    c.shapes.forEach((theirs, i) => {
      const m = mine[i];
      assert.equal(m[0], theirs[0], `${what}: shape ${i}`);
      theirs.forEach((v, k) => {
        const attr = k === 0 ? "tag" : (V.attributes[theirs[0]] ?? ["x", "y", "text"])[k - 1];
        assert.ok(
          same(m[k], v),
          `${what}: shape ${i} (${theirs[0]}) ${attr} is ${m[k]}, normlab's ${v}`,
        );
      });
    });
  }
  const tags = new Set(V.cases.flatMap((c) => c.shapes.map((s) => s[0])));
  assert.deepEqual([...tags].sort(), ["circle", "line", "polygon", "rect", "svg", "value"]);
});

// The line plots have no vectors: the page lays them out for itself (legend rows, margins, the
// page's type size), where normlab.views.render.line_plot_svg draws small plots for the widget.
test("an axis's ticks are normlab's nice_ticks: round steps, exact decimals, never -0", () => {
  for (const c of V.ticks) {
    const { ticks, decimals } = niceTicks(c.lo, c.hi, c.most);
    assert.equal(decimals, c.decimals, `${c.lo}..${c.hi}`);
    assert.equal(ticks.length, c.ticks.length, `${c.lo}..${c.hi}`);
    ticks.forEach((t, k) =>
      assert.ok(Math.abs(t - c.ticks[k]) <= 1e-12 * Math.max(1, Math.abs(t))),
    );
    assert.deepEqual(tickLabels(ticks, decimals), c.labels);
  }
  assert.throws(() => niceTicks(1, 1), /lo < hi/);
  assert.throws(() => niceTicks(0, 1, 1), /at least 2/);
});

test("the weights plot at w = 0 labels its axis with round ticks and never prints -0.00", () => {
  const ticks = (svg) =>
    [...svg.matchAll(/<text x="40" [^>]*text-anchor="end" fill="#444">([^<]*)</g)].map((m) => m[1]); // the y axis
  const labels = ticks(weightsSvg([new Float64Array(5), new Float64Array(5)]));
  assert.deepEqual(labels, ["-0.04", "-0.02", "0.00", "0.02", "0.04"]);
  const small = ticks(linePlotSvg([{ label: "a", values: [-0.28, 0.39], colour: "#000" }]));
  assert.deepEqual(small, ["-0.2", "0.0", "0.2", "0.4"]); // the axis read 0.39 / 0.05 / -0.28
});

test("the grid's overlay comes in pieces: one per state (its arrows), then the robot", () => {
  const w = paperWorld("6x6");
  const A = w.nActions;
  const policy = new Float64Array(w.nStates * A).map((_, i) => ((i * 7) % 11) / 20);
  const drawn = gridParts(w, { state: 3, action: 1, policy, title: "the 6x6" });
  assert.equal(drawn.pieces.length, w.nStates + 1);
  assert.equal(drawn.pieces.join(""), drawn.overlay);
  assert.equal(
    drawn.base + drawn.overlay + "</svg>",
    gridSvg(w, { state: 3, action: 1, policy, title: "the 6x6" }),
  );
  const goal = w.goalMask.findIndex(Boolean);
  assert.equal(drawn.pieces[goal], ""); // no arrows on the goal
  const drawnStates = drawn.pieces.slice(0, -1).filter((p) => p !== "").length;
  assert.ok(drawnStates > 20, `${drawnStates} states with arrows`);
  drawn.pieces.slice(0, -1).forEach((p, s) => {
    // a state's arrows start at its own cell's centre
    const cx = (1 + (s % w.cols) * 46 + 23).toFixed(1);
    if (p !== "")
      assert.ok(p.includes(`x1="${cx}"`) || p.includes(`cx="${cx}"`), `state ${s}: ${p}`);
  });
  assert.match(drawn.pieces[w.nStates], /class="nl-robot"/);
  // without the policy (the study protocol hides it), the same number of pieces, empty
  const hidden = gridParts(w, { state: 3, action: null, policy: null, title: "the 6x6" });
  assert.equal(hidden.pieces.length, w.nStates + 1);
  assert.ok(hidden.pieces.slice(0, -1).every((p) => p === ""));
});

test("a frozen series' lines are reused only at the same scale", () => {
  const values = [0, 0.5, NaN, 0.25, 1];
  const frozen = Object.freeze(values.slice());
  const line = (v) => ({ label: "w0", values: v, colour: "#123456", dash: "5,3" });
  for (const opts of [{}, { xMax: 10 }, { width: 200, yRange: [0, 2] }, {}]) {
    const mine = linePlotParts([line(frozen), line([0.1, 0.2])], opts);
    const fresh = linePlotParts([line(values.slice()), line([0.1, 0.2])], opts);
    assert.deepEqual(mine, fresh, JSON.stringify(opts));
  }
});
