// Feedback objects: what a teacher (automated or human) gives the robot (paper Sec. III-C).
// Mirrors normlab.core.feedback: an instruction names the action the teacher wants in a state (a
// one-step demonstration); an evaluation scores the action the robot proposed with a finite
// scalar f (an advantage, or a person's rating on the study's 5-point scale times a scale).

/** The study's 5-point evaluation scale (Sec. III-A). */
export const RATINGS = Object.freeze([-2, -1, 0, 1, 2]);

/**
 * f = rating * scale for a person's rating (TeachingSession): normlab's choice, the same as
 * normlab.core.feedback.DEFAULT_RATING_SCALE (a rating of +-1 at the median advantage of the paper's
 * evaluative teacher). Files without a rating_scale keep 1.
 */
export const DEFAULT_RATING_SCALE = 0.2;

/** A state or action index: an int >= 0 (normlab.core.feedback._index). */
function index(value, name) {
  if (!Number.isInteger(value))
    throw new TypeError(`${name} must be an int, got ${JSON.stringify(value)}`);
  if (value < 0) throw new RangeError(`${name} must be >= 0, got ${value}`);
  return value;
}

/** The teacher shows the action it wants in ``state``; value NaN keeps tables rectangular. */
export function instruction(state, action) {
  return Object.freeze({
    kind: "instruction",
    state: index(state, "state"),
    action: index(action, "action"),
    value: NaN,
  });
}

/** The teacher scores the robot's proposed ``action`` in ``state`` with a finite ``value``. */
export function evaluation(state, action, value) {
  const s = index(state, "state");
  const a = index(action, "action");
  if (typeof value !== "number" || !Number.isFinite(value)) {
    throw new Error(`evaluation value must be a finite number, got ${JSON.stringify(value)}`);
  }
  return Object.freeze({ kind: "evaluation", state: s, action: a, value });
}

/** A person's rating on the 5-point scale -2..+2, times ``scale`` (> 0; DEFAULT_RATING_SCALE unless given), as f (Evaluation.from_rating). */
export function fromRating(state, action, rating, scale = DEFAULT_RATING_SCALE) {
  if (!RATINGS.includes(rating)) {
    throw new Error(`rating must be one of [-2, -1, 0, 1, 2], got ${JSON.stringify(rating)}`);
  }
  if (typeof scale !== "number" || !Number.isFinite(scale) || !(scale > 0)) {
    throw new Error(`rating scale must be a finite number > 0, got ${JSON.stringify(scale)}`);
  }
  return evaluation(state, action, rating * scale);
}

/** The JSON record of a feedback item (Instruction.to_dict / Evaluation.to_dict). */
export function feedbackToDict(fb) {
  const d = { kind: fb.kind, state: fb.state, action: fb.action };
  if (fb.kind === "evaluation") d.value = fb.value;
  return d;
}
