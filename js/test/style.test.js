import { test } from "node:test";
import assert from "node:assert/strict";
import {
  arrowHead,
  arrowLength,
  arrowStay,
  policyOpacity,
  STYLE,
  textColourOn,
} from "../src/core/style.js";
import { assertClose, vectors } from "./_vectors.js";

const V = vectors("style");

test("the palette, arrows and glyphs are normlab.views.style's", () => {
  assert.deepEqual(STYLE.featureColours, V.feature_colours);
  assert.deepEqual(STYLE.lineColours, V.line_colours);
  assert.deepEqual(STYLE.mixtureColours, V.mixture_colours);
  assert.deepEqual(
    [
      STYLE.goalColour,
      STYLE.violationColour,
      STYLE.proposalColour,
      STYLE.policyColour,
      STYLE.robotColour,
    ],
    [V.goal_colour, V.violation_colour, V.proposal_colour, V.policy_colour, V.robot_colour],
  );
  assert.deepEqual(STYLE.actionArrows, V.action_arrows);
  assert.deepEqual({ ...STYLE.arrows }, V.arrows);
  for (const [p, o] of Object.entries(V.policy_opacity)) assert.equal(policyOpacity(Number(p)), o);
  for (const [fill, ink] of Object.entries(V.text_colour_on))
    assert.equal(textColourOn(fill), ink, fill);
  assert.ok(
    STYLE.fontPx >= Math.floor(V.min_text_px),
    "SVG text at least the page's smallest body text",
  );
});

test("the arrow geometry is normlab.views.style.ARROWS': lengths, STAY dots and heads", () => {
  for (const [p, length] of V.arrow_lengths)
    assertClose([arrowLength(p)], [length], `length(${p})`);
  for (const [p, r] of V.arrow_stays) assertClose([arrowStay(p)], [r], `stay(${p})`);
  for (const [length, width, headLength, headWidth] of V.arrow_heads) {
    assertClose(arrowHead(length, width), [headLength, headWidth], `head(${length}, ${width})`);
  }
});
