// Feature worlds: the MDP/R the robot acts in (paper Sec. III-B, Fig. 1).
// Mirrors normlab.core.worlds for deterministic worlds: states flattened row-major
// (s = r * cols + c, row 0 at the top), five actions UP, RIGHT, DOWN, LEFT, STAY,
// a move off the grid leaves the robot where it is, one-hot features phi(s).
// Shape letters: S states, A actions, F features. Arrays are flat, row-major:
// phi is (S, F), next is (S, A), masks are (S,) or (S, A).

export const ACTIONS = Object.freeze(["up", "right", "down", "left", "stay"]);
export const UP = 0,
  RIGHT = 1,
  DOWN = 2,
  LEFT = 3,
  STAY = 4;
/** (row, col) displacement of each action. */
export const ACTION_DELTAS = Object.freeze([
  [-1, 0],
  [0, 1],
  [1, 0],
  [0, -1],
  [0, 0],
]);
export const FEATURE_NAMES = Object.freeze(["white", "blue", "orange", "yellow", "green"]);

const M3 = [
  [1, 2, 4],
  [2, 3, 1],
  [0, 1, 3],
];
/** The paper's maps (reference notes): the 3x3 rooms, its 2x2 blow-up 6x6, and World 1. */
export const PAPER_MAPS = Object.freeze({
  "3x3": M3,
  "6x6": M3.flatMap((row) => [row.flatMap((f) => [f, f]), row.flatMap((f) => [f, f])]),
  "5x10": [
    [0, 0, 1, 1, 0, 0, 0, 2, 2, 4],
    [0, 0, 1, 1, 0, 0, 0, 0, 0, 0],
    [0, 0, 0, 0, 0, 0, 0, 0, 0, 0],
    [0, 0, 3, 3, 3, 3, 3, 3, 0, 0],
    [0, 0, 0, 0, 3, 3, 3, 3, 0, 0],
  ],
});
const ALIASES = { world1: "5x10", "world 1": "5x10" };

function featureList(values, name) {
  const list = Number.isInteger(values) ? [values] : values;
  if (!Array.isArray(list) || !list.every((f) => Number.isInteger(f))) {
    throw new TypeError(
      `${name} must be a feature index or a list of them, got ${JSON.stringify(values)}`,
    );
  }
  return list.slice(); // order kept, as normlab keeps it (it is written into session files)
}

/**
 * A deterministic world: features phi (S, F) and a next-state table (S, A).
 * Mirrors normlab.core.worlds.World restricted to deterministic transitions.
 */
export class World {
  /**
   * @param {number[][]} features (S, F) rows of phi(s)
   * @param {number[][]} nextStates (S, A) successor of each (s, a)
   * @param {{goalFeatures?: number[], violatingFeatures?: number[], startFeatures?: number[], name?: string}} options
   */
  constructor(
    features,
    nextStates,
    { goalFeatures = [4], violatingFeatures = [3], startFeatures = [0], name = "world" } = {},
  ) {
    const S = features.length;
    if (!S || !Array.isArray(features[0]) || !features[0].length) {
      throw new Error(
        `features must have shape (S, F) with S, F > 0, got ${JSON.stringify(features).slice(0, 80)}`,
      );
    }
    const F = features[0].length;
    if (!Array.isArray(nextStates) || nextStates.length !== S) {
      throw new Error(
        `next states must have ${S} rows (one per state), got ${nextStates && nextStates.length}`,
      );
    }
    const A = nextStates[0].length;
    this.nStates = S;
    this.nActions = A;
    this.nFeatures = F;
    this.name = name;
    this.phi = new Float64Array(S * F);
    this.next = new Int32Array(S * A);
    for (let s = 0; s < S; s++) {
      if (features[s].length !== F)
        throw new Error(`features row ${s} has ${features[s].length} entries, expected ${F}`);
      for (let f = 0; f < F; f++) {
        const x = features[s][f];
        if (!Number.isFinite(x)) throw new Error(`features must be finite, got ${x} at state ${s}`);
        this.phi[s * F + f] = x;
      }
      if (nextStates[s].length !== A)
        throw new Error(`next states row ${s} has ${nextStates[s].length} entries, expected ${A}`);
      for (let a = 0; a < A; a++) {
        const z = nextStates[s][a];
        if (!Number.isInteger(z) || z < 0 || z >= S)
          throw new Error(`next state ${z} of (${s}, ${a}) is not a state 0..${S - 1}`);
        this.next[s * A + a] = z;
      }
    }
    this.goalFeatures = this.checkFeatures(goalFeatures, "goal features");
    this.violatingFeatures = this.checkFeatures(violatingFeatures, "violating features", true);
    this.startFeatures = this.checkFeatures(startFeatures, "start features");
    this.goalMask = this.statesWith(this.goalFeatures);
    if (this.goalMask.every((g) => g))
      throw new Error("every state is a goal: nothing to learn (no non-goal states)");
    this.violationMask = this.statesWith(this.violatingFeatures);
    const starts = this.statesWith(this.startFeatures);
    this.startStates = [];
    for (let s = 0; s < S; s++) if (starts[s] && !this.goalMask[s]) this.startStates.push(s);
    // (S, A): actions that are not wall bumps; STAY is always allowed (world.action_mask())
    this.actionMask = new Uint8Array(S * A);
    for (let s = 0; s < S; s++) {
      for (let a = 0; a < A; a++)
        this.actionMask[s * A + a] = this.next[s * A + a] !== s || a === STAY ? 1 : 0;
    }
  }

  checkFeatures(values, name, allowEmpty = false) {
    const feats = featureList(values, name);
    if (!feats.length && !allowEmpty)
      throw new Error(`${name} must name at least one feature, got ${JSON.stringify(values)}`);
    for (const f of feats) {
      if (f < 0 || f >= this.nFeatures) {
        throw new Error(
          `${name}: feature ${f} is not in this world (features are 0..${this.nFeatures - 1})`,
        );
      }
      let any = false;
      for (let s = 0; s < this.nStates; s++) if (this.phi[s * this.nFeatures + f] > 0) any = true;
      if (!any) throw new Error(`${name}: no state of '${this.name}' has feature ${f}`);
    }
    return feats;
  }

  /** (S,) booleans: states having any of ``feats``. */
  statesWith(feats) {
    const F = this.nFeatures;
    const out = new Array(this.nStates).fill(false);
    for (let s = 0; s < this.nStates; s++)
      for (const f of feats) if (this.phi[s * F + f] > 0) out[s] = true;
    return out;
  }

  get goalStates() {
    return this.goalMask.flatMap((g, s) => (g ? [s] : []));
  }

  get violationStates() {
    return this.violationMask.flatMap((v, s) => (v ? [s] : []));
  }

  /** The index of each state's largest feature (its colour for one-hot worlds). */
  get stateFeatures() {
    const F = this.nFeatures;
    return Array.from({ length: this.nStates }, (_, s) => {
      let best = 0;
      for (let f = 1; f < F; f++) if (this.phi[s * F + f] > this.phi[s * F + best]) best = f;
      return best;
    });
  }

  /** A copy of this world under another context V (given as features). */
  withContext(violatingFeatures) {
    const copy = Object.create(Object.getPrototypeOf(this));
    Object.assign(copy, this);
    copy.violatingFeatures = this.checkFeatures(violatingFeatures, "violating features", true);
    copy.violationMask = this.statesWith(copy.violatingFeatures);
    return copy;
  }

  checkState(state, name = "state") {
    if (!Number.isInteger(state))
      throw new TypeError(`${name} must be an int, got ${JSON.stringify(state)}`);
    if (state < 0 || state >= this.nStates) {
      throw new RangeError(
        `${name} ${state} is out of range: '${this.name}' has states 0..${this.nStates - 1}`,
      );
    }
    return state;
  }

  checkAction(action, name = "action") {
    if (!Number.isInteger(action))
      throw new TypeError(`${name} must be an int or action, got ${JSON.stringify(action)}`);
    if (action < 0 || action >= this.nActions) {
      throw new RangeError(
        `${name} ${action} is out of range: actions are 0..${this.nActions - 1}`,
      );
    }
    return action;
  }
}

/** Parse a feature map: rows of ints, or ASCII digits (one row a line; digits may be space separated). */
export function parseFeatureMap(featureMap) {
  let rows = featureMap;
  if (typeof featureMap === "string") {
    rows = featureMap
      .split("\n")
      .map((l) => l.trim())
      .filter(Boolean)
      .map((l) =>
        (/\s/.test(l) ? l.split(/\s+/) : [...l]).map((t) => {
          if (!/^\d+$/.test(t)) throw new Error(`feature map line '${l}' is not a row of integers`);
          return Number(t);
        }),
      );
  }
  if (!Array.isArray(rows) || !rows.length || !Array.isArray(rows[0]) || !rows[0].length) {
    throw new Error(`feature map must be a non-empty 2-D grid, got ${JSON.stringify(featureMap)}`);
  }
  const lengths = new Set(rows.map((r) => r.length));
  if (lengths.size > 1)
    throw new Error(
      `feature map is ragged: row lengths ${JSON.stringify(rows.map((r) => r.length))}`,
    );
  for (const row of rows) {
    for (const v of row) {
      if (!Number.isInteger(v) || v < 0)
        throw new Error(
          `feature map entries must be non-negative integers, got ${JSON.stringify(v)}`,
        );
    }
  }
  return rows.map((r) => r.slice());
}

/** A grid of cells, one feature each, with the five actions (mirrors normlab.core.worlds.GridWorld). */
export class GridWorld extends World {
  constructor(
    featureMap,
    { goalFeatures = [4], violatingFeatures = [3], startFeatures = [0], nFeatures, name } = {},
  ) {
    const fmap = parseFeatureMap(featureMap);
    const rows = fmap.length,
      cols = fmap[0].length;
    const top = Math.max(...fmap.flat()) + 1;
    const F = nFeatures === undefined ? Math.max(top, FEATURE_NAMES.length) : nFeatures;
    if (!Number.isInteger(F) || F < top)
      throw new Error(`n_features must be an int >= ${top} for this map, got ${nFeatures}`);
    const features = [],
      nextStates = [];
    for (let s = 0; s < rows * cols; s++) {
      const r = Math.floor(s / cols),
        c = s % cols;
      const phi = new Array(F).fill(0);
      phi[fmap[r][c]] = 1;
      features.push(phi);
      nextStates.push(
        ACTION_DELTAS.map(([dr, dc]) => {
          const rr = r + dr,
            cc = c + dc;
          return rr >= 0 && rr < rows && cc >= 0 && cc < cols ? rr * cols + cc : s;
        }),
      );
    }
    super(features, nextStates, {
      goalFeatures,
      violatingFeatures,
      startFeatures,
      name: name || `${rows}x${cols}`,
    });
    this.featureMap = fmap;
    this.rows = rows;
    this.cols = cols;
  }

  state(row, col) {
    if (!(row >= 0 && row < this.rows && col >= 0 && col < this.cols)) {
      throw new RangeError(`cell (${row}, ${col}) is off the ${this.rows}x${this.cols} grid`);
    }
    return row * this.cols + col;
  }

  cell(state) {
    this.checkState(state);
    return [Math.floor(state / this.cols), state % this.cols];
  }
}

/** One of the paper's worlds by name: "6x6", "3x3" or "5x10" ("World 1"); F = 5, goal feature 4. */
export function paperWorld(name, violatingFeatures = [3]) {
  const key = ALIASES[String(name).toLowerCase()] || String(name).toLowerCase();
  if (!(key in PAPER_MAPS)) {
    throw new Error(
      `unknown paper world '${name}': expected one of ${JSON.stringify(Object.keys(PAPER_MAPS).sort())}`,
    );
  }
  return new GridWorld(PAPER_MAPS[key], {
    goalFeatures: [4],
    violatingFeatures,
    nFeatures: 5,
    name: key,
  });
}
