import { test } from "node:test";
import assert from "node:assert/strict";
import { parseMarkup } from "../src/page/morph.js";
import { gridParts, linePlotParts } from "../src/core/render.js";
import { paperWorld } from "../src/core/worlds.js";

/** The tree back as markup (attributes quoted, text escaped as esc() does). */
function serialise(nodes) {
  const esc = (s) =>
    s.replace(
      /[&<>"']/g,
      (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c],
    );
  return nodes
    .map((n) => {
      if (typeof n === "string") return esc(n);
      const attrs = n.attrs.map(([k, v]) => ` ${k}="${esc(v)}"`).join("");
      return `<${n.tag}${attrs}>${serialise(n.children)}</${n.tag}>`;
    })
    .join("");
}

test("the views' markup reads as a tree: tags, attributes, decoded text, void <br>", () => {
  const tree = parseMarkup(
    `step <b class="nl-proposed">→ up</b><br><span title="a &amp; b">π(·|s): &lt;0.20&#39;</span>`,
  );
  assert.deepEqual(tree, [
    "step ",
    { tag: "b", attrs: [["class", "nl-proposed"]], children: ["→ up"] },
    { tag: "br", attrs: [], children: [] },
    { tag: "span", attrs: [["title", "a & b"]], children: ["π(·|s): <0.20'"] },
  ]);
});

test("a grid's arrows and a plot's pieces parse back to the same markup", () => {
  const world = paperWorld("6x6");
  const A = world.nActions;
  const policy = new Float64Array(world.nStates * A).map((_, i) => ((i * 7) % 11) / 20);
  const { overlay } = gridParts(world, { state: 3, action: 1, policy, title: "the 6x6" });
  const series = [{ label: "w0", values: [0, 0.5, NaN, 0.25, 1], colour: "#123456", dash: "5,3" }];
  const { pieces } = linePlotParts(series, { title: "a & b" });
  for (const markup of [overlay, ...pieces]) {
    const tree = parseMarkup(markup);
    assert.notEqual(tree, null, markup.slice(0, 80));
    // every element written as <x ...></x>: the same tree again
    assert.deepEqual(parseMarkup(serialise(tree)), tree);
    assert.ok(tree.length > 0);
  }
  const arrows = parseMarkup(overlay).filter((n) => n.tag === "g");
  assert.ok(arrows.length > 20, `${arrows.length} arrows`);
  assert.deepEqual(
    arrows[0].children.map((n) => n.tag),
    ["line", "polygon"],
  );
});

test("markup outside the plain dialect is left to the browser (null)", () => {
  for (const bad of [
    "<!-- a comment -->",
    "<b>unclosed",
    "</b>",
    "<b></i>",
    "a &nbsp; b",
    "<td colspan=3>x</td>",
    "<b class='single'>x</b>",
    "a > b",
    "<b",
  ]) {
    assert.equal(parseMarkup(bad), null, bad);
  }
  assert.deepEqual(parseMarkup(""), []);
});
