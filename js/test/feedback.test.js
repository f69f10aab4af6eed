import { test } from "node:test";
import assert from "node:assert/strict";
import {
  DEFAULT_RATING_SCALE,
  evaluation,
  feedbackToDict,
  fromRating,
  instruction,
  RATINGS,
} from "../src/core/feedback.js";
import { vectors } from "./_vectors.js";

const V = vectors("feedback");
const MAKERS = { instruction, evaluation, from_rating: fromRating };

test("the rating scale is normlab's", () => {
  assert.deepEqual(RATINGS, V.ratings);
  assert.equal(DEFAULT_RATING_SCALE, V.default_rating_scale);
});

test("every feedback normlab makes is made here, and every one it refuses is refused", () => {
  for (const c of V.calls) {
    const what = `${c.fn}(${JSON.stringify(c.args).slice(1, -1)})`;
    if (c.refused) {
      assert.throws(
        () => MAKERS[c.fn](...c.args),
        Error,
        `${what}: normlab refuses it (${c.error})`,
      );
    } else {
      assert.deepEqual(feedbackToDict(MAKERS[c.fn](...c.args)), c.out, what);
    }
  }
  assert.ok(V.calls.some((c) => c.refused) && V.calls.some((c) => !c.refused));
});

test("an instruction carries no value; feedback is frozen", () => {
  const fb = instruction(3, 1);
  assert.ok(Number.isNaN(fb.value));
  assert.throws(() => {
    fb.state = 4; // modules are strict: writing a frozen field throws
  }, TypeError);
});

test("a rating is scaled as a session scales it unless told (DEFAULT_RATING_SCALE)", () => {
  assert.equal(fromRating(0, 0, 2).value, 2 * DEFAULT_RATING_SCALE);
  assert.equal(fromRating(0, 0, 2, 1).value, 2);
});
