// State abstraction: teach "which rooms are acceptable" on a coarse world (paper Sec. I, V).
// Mirrors normlab.core.abstraction's block_abstraction: rooms of block x block cells become
// abstract states k = m(s); each room takes its cells' feature ("uniform": every room of one
// feature, as the 6x6 -> 3x3; "majority": the most common, a goal cell making a goal room).
// Because rewards are feature based, weights learned on the rooms are a reward on the cells as
// they stand (liftWeights is the identity on w).

import { GridWorld } from "./worlds.js";

export class StateAbstraction {
  constructor(ground, abstract, mapping) {
    if (mapping.length !== ground.nStates)
      throw new Error(`mapping must be ${ground.nStates} ints (one per ground state)`);
    this.ground = ground;
    this.abstract = abstract;
    this.mapping = Int32Array.from(mapping);
  }

  projectState(state) {
    return this.mapping[this.ground.checkState(state)];
  }

  /** Abstract weights (F,) as ground weights: the same reward on features. */
  liftWeights(w) {
    return Float64Array.from(w);
  }
}

/** Rooms of ``block`` x ``block`` cells as abstract states (normlab.block_abstraction). */
export function blockAbstraction(ground, block = 2, rule = "uniform") {
  if (!(ground instanceof GridWorld)) throw new TypeError("block_abstraction needs a GridWorld");
  const [br, bc] = Array.isArray(block) ? block : [block, block];
  if (br < 1 || bc < 1 || ground.rows % br || ground.cols % bc) {
    throw new Error(`block [${br}, ${bc}] must divide the ${ground.rows}x${ground.cols} grid`);
  }
  if (rule !== "uniform" && rule !== "majority")
    throw new Error(`rule must be 'uniform' or 'majority', got '${rule}'`);
  const kr = ground.rows / br,
    kc = ground.cols / bc;
  const fmap = [];
  for (let i = 0; i < kr; i++) {
    const row = [];
    for (let j = 0; j < kc; j++) {
      const counts = new Map();
      for (let r = i * br; r < (i + 1) * br; r++) {
        for (let c = j * bc; c < (j + 1) * bc; c++) {
          const f = ground.featureMap[r][c];
          counts.set(f, (counts.get(f) || 0) + 1);
        }
      }
      if (rule === "uniform" && counts.size > 1) {
        throw new Error(
          `room (${i}, ${j}) mixes features ` +
            `${JSON.stringify([...counts.keys()].sort((a, b) => a - b))}; use rule='majority'`,
        );
      }
      const goals = [...counts.keys()].filter((f) => ground.goalFeatures.includes(f));
      if (goals.length) {
        row.push(Math.min(...goals));
        continue;
      }
      const top = Math.max(...counts.values());
      row.push(Math.min(...[...counts].filter(([, n]) => n === top).map(([f]) => f)));
    }
    fmap.push(row);
  }
  const kept = ground.violatingFeatures.filter((f) => fmap.some((row) => row.includes(f)));
  const abstract = new GridWorld(fmap, {
    goalFeatures: ground.goalFeatures,
    violatingFeatures: kept,
    startFeatures: ground.startFeatures,
    nFeatures: ground.nFeatures,
    name: `${kr}x${kc} rooms of ${ground.name}`,
  });
  const mapping = Array.from({ length: ground.nStates }, (_, s) => {
    const r = Math.floor(s / ground.cols),
      c = s % ground.cols;
    return Math.floor(r / br) * kc + Math.floor(c / bc);
  });
  return new StateAbstraction(ground, abstract, mapping);
}
