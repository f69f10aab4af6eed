// World descriptions in session files: a world as JSON, and back, checked field by field. The
// mirror of normlab.teach.world_specs. A description names a paper world ("type": "paper"), gives a
// grid by its feature map ("grid") or a general deterministic world by its features and next-state
// table ("world"), with the goal, context and start features and a name. worldFromSpec reads one
// from an untrusted file: its size is bounded by the limits before the world is built, unknown and
// missing fields are refused, and the description must be exactly what worldSpec writes for the
// world it builds.

import { checkLimit, LIMITS } from "./session_limits.js";
import { GridWorld, PAPER_MAPS, World, paperWorld } from "./worlds.js";

const COMMON = ["goal_features", "violating_features", "start_features", "name"];
/** The fields of each type of description (normlab.teach.world_specs._SPEC_KEYS). */
export const SPEC_KEYS = Object.freeze({
  paper: Object.freeze(["type", "paper", ...COMMON]),
  grid: Object.freeze(["type", "feature_map", "n_features", ...COMMON]),
  world: Object.freeze(["type", "features", "next_states", ...COMMON]),
});

/** A JSON description of a world from which worldFromSpec rebuilds it (world_spec). */
export function worldSpec(world, paperName = null) {
  const base = {
    goal_features: world.goalFeatures.slice(),
    violating_features: world.violatingFeatures.slice(),
    start_features: world.startFeatures.slice(),
    name: world.name,
  };
  if (paperName !== null) return { type: "paper", paper: paperName, ...base };
  if (world instanceof GridWorld) {
    return {
      type: "grid",
      feature_map: world.featureMap.map((r) => r.slice()),
      n_features: world.nFeatures,
      ...base,
    };
  }
  const S = world.nStates;
  const A = world.nActions;
  const F = world.nFeatures;
  return {
    type: "world",
    features: Array.from({ length: S }, (_, s) =>
      Array.from(world.phi.subarray(s * F, (s + 1) * F)),
    ),
    next_states: Array.from({ length: S }, (_, s) =>
      Array.from(world.next.subarray(s * A, (s + 1) * A)),
    ),
    ...base,
  };
}

/** A world description without its label and context: the map itself (strip_name). */
export function stripName(spec) {
  return Object.fromEntries(
    Object.entries(spec).filter(([k]) => k !== "name" && k !== "violating_features"),
  );
}

/**
 * Raise unless the world a description gives is within the limits (states, actions, features),
 * before it is built. A malformed description passes here: worldFromSpec names what is wrong.
 */
export function checkWorldSpec(spec, limits = LIMITS) {
  if (!spec || typeof spec !== "object") return;
  const len = (x) => (Array.isArray(x) ? x.length : 0);
  if (spec.type === "grid") {
    const fm = spec.feature_map;
    const cells = Array.isArray(fm) ? fm.reduce((n, row) => n + len(row), 0) : 0;
    checkLimit("maxStates", cells, "world states", limits);
    if (typeof spec.n_features === "number")
      checkLimit("maxFeatures", spec.n_features, "features", limits);
  } else if (spec.type === "world") {
    checkLimit("maxStates", len(spec.features), "world states", limits);
    checkLimit("maxFeatures", len(len(spec.features) ? spec.features[0] : []), "features", limits);
    checkLimit(
      "maxActions",
      len(len(spec.next_states) ? spec.next_states[0] : []),
      "actions",
      limits,
    );
  }
}

const short = (x) => {
  const text = JSON.stringify(x) ?? String(x);
  return text.length <= 60 ? text : `${text.slice(0, 57)}...`;
};

/**
 * The world of a JSON description (world_from_spec), checked against ``limits`` before it is
 * built and field by field after: the description must be exactly worldSpec of the world it
 * describes. Errors start with "session file:" and name the field.
 */
export function worldFromSpec(spec, limits = LIMITS) {
  if (!spec || typeof spec !== "object" || Array.isArray(spec) || !("type" in spec)) {
    throw new Error(`session file: 'world' must be an object with a 'type', got ${short(spec)}`);
  }
  const keys = SPEC_KEYS[spec.type];
  if (typeof spec.type !== "string" || keys === undefined) {
    throw new Error(`session file: unknown world type ${short(spec.type)}`);
  }
  const missing = keys.filter((k) => !(k in spec)).sort();
  if (missing.length) {
    throw new Error(
      `session file: world description lacks ${missing.map((k) => `'${k}'`).join(", ")}`,
    );
  }
  const unknown = Object.keys(spec)
    .filter((k) => !keys.includes(k))
    .sort();
  if (unknown.length)
    throw new Error(`session file: world description has unknown fields ${short(unknown)}`);
  const tables = { paper: [], grid: ["feature_map"], world: ["features", "next_states"] }[
    spec.type
  ];
  for (const k of tables) {
    if (!Array.isArray(spec[k]))
      throw new Error(`session file: world.'${k}' must be a list, got ${short(spec[k])}`);
  }
  checkWorldSpec(spec, limits); // sizes first: building a world of a million states is work too
  const opts = {
    goalFeatures: spec.goal_features,
    violatingFeatures: spec.violating_features,
    startFeatures: spec.start_features,
    name: spec.name,
  };
  let world;
  try {
    if (spec.type === "paper") {
      const names = Object.keys(PAPER_MAPS).sort();
      if (!names.includes(spec.paper)) {
        throw new Error(
          `session file: world.'paper' must be one of ${JSON.stringify(names)}, got ${short(spec.paper)}`,
        );
      }
      world = paperWorld(spec.paper, spec.violating_features);
    } else if (spec.type === "grid")
      world = new GridWorld(spec.feature_map, { ...opts, nFeatures: spec.n_features });
    else world = new World(spec.features, spec.next_states, opts);
  } catch (e) {
    if (e.message.startsWith("session file")) throw e;
    throw new Error(`session file: bad world description (${e.message})`, { cause: e });
  }
  const again = worldSpec(world, spec.type === "paper" ? spec.paper : null);
  for (const k of keys) {
    if (JSON.stringify(again[k]) !== JSON.stringify(spec[k])) {
      throw new Error(
        `session file: world.'${k}' is ${short(spec[k])}, but the world it describes has ${short(again[k])}`,
      );
    }
  }
  return world;
}
