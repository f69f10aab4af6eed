// js/src/core/random.js against numpy's own draws (test/vectors/random.json, written by
// tools/generate/make_js_vectors.py). Every comparison is exact: integers, uint64 strings, doubles with
// Object.is (assert.strictEqual), and the full generator state after every call.
import assert from "node:assert/strict";
import { test } from "node:test";

import {
  coerceToUint32Array,
  defaultRng,
  Generator,
  PCG64,
  SeedSequence,
} from "../src/core/random.js";

import { vectors } from "./_vectors.js";

const V = vectors("random");

// Seeds are stored with every integer as a decimal string; numpy reads those like ints.
const asBigInt = (s) => (Array.isArray(s) ? s.map(asBigInt) : BigInt(s));
const allSafe = (s) =>
  Array.isArray(s) ? s.every(allSafe) : Number.isSafeInteger(Number(s)) && String(Number(s)) === s;
const asNumber = (s) => (Array.isArray(s) ? s.map(asNumber) : Number(s));
/** The seed in every form the port accepts: strings, BigInts and (when exact) numbers. */
function seedForms(seed) {
  const forms = [seed, asBigInt(seed)];
  if (allSafe(seed)) forms.push(asNumber(seed));
  return forms;
}

/** One stream call, as tools/generate/make_js_vectors.py's _apply makes it in Python. */
function apply(rng, { op, args, kwargs }) {
  switch (op) {
    case "integers":
      return rng.integers(...args);
    case "random":
      return rng.random();
    case "choice":
      return rng.choice(args[0], args[1], kwargs);
    case "uint32":
      return rng.bitGenerator.nextUint32();
    case "uint64":
      return rng.bitGenerator.nextUint64().toString();
    default:
      throw new Error(`unknown op ${op}`);
  }
}

const ss0 = (entropy) => new SeedSequence(entropy);

test("SeedSequence: words, pool and generate_state equal numpy's", () => {
  assert.ok(V.seed_sequences.length >= 20);
  for (const c of V.seed_sequences) {
    const label = JSON.stringify([c.entropy, c.spawn_key]);
    for (const entropy of seedForms(c.entropy)) {
      const ss = new SeedSequence(entropy, { spawnKey: c.spawn_key });
      assert.deepEqual(coerceToUint32Array(entropy), c.words, label);
      assert.deepEqual(Array.from(ss.pool), c.pool, label);
      assert.deepEqual(Array.from(ss.generateState(8)), c.state_uint32, label);
      assert.deepEqual(Array.from(ss.generateState(4, "uint64"), String), c.state_uint64, label);
      assert.deepEqual(new PCG64(ss).state, c.pcg64, label);
    }
    if (c.spawn_key.length === 0) {
      assert.deepEqual(ss0(c.entropy).assembledEntropy(), c.words, label);
      assert.deepEqual(defaultRng(c.entropy).getState(), c.pcg64, label);
    }
  }
});

test("PCG64: raw uint64, buffered uint32 and doubles equal numpy's", () => {
  for (const c of V.raw) {
    for (const seed of seedForms(c.seed)) {
      const bg = new PCG64(seed);
      assert.deepEqual(bg.randomRaw(c.uint64.length).map(String), c.uint64);
      const bg32 = new PCG64(seed);
      assert.deepEqual(
        c.uint32.map(() => bg32.nextUint32()),
        c.uint32,
      );
      assert.deepEqual(bg32.state, c.uint32_state); // odd count: half an output is kept
      const g = defaultRng(seed);
      for (const x of c.random) assert.equal(g.random(), x); // Object.is: bit for bit
    }
  }
});

test("Generator streams: every call and the state after it equal numpy's", () => {
  let calls = 0;
  for (const s of V.streams) {
    const rng = defaultRng(s.seed);
    s.calls.forEach((c, i) => {
      const where =
        `seed ${JSON.stringify(s.seed)}, call ${i}: ${c.op}(${c.args.join(", ")}) ` +
        `${JSON.stringify(c.kwargs)}`;
      assert.deepEqual(apply(rng, c), c.out, where);
      assert.deepEqual(rng.getState(), c.state, where);
      calls++;
    });
    assert.deepEqual(rng.getState(), s.state);
  }
  assert.ok(calls >= 400, `only ${calls} calls in the vectors`);
});

test("every stream call replays from numpy's recorded state alone", () => {
  // Restoring a state (here, numpy's own dict as JSON) into any generator must reproduce the
  // next call, including a half-used 32-bit output.
  for (const s of V.streams) {
    let state = defaultRng(s.seed).getState();
    for (const c of s.calls) {
      const rng = defaultRng(987654321);
      rng.setState(state);
      assert.deepEqual(apply(rng, c), c.out);
      state = c.state;
    }
  }
});

test("state save/restore undoes a draw", () => {
  const rng = defaultRng([12345, 0]);
  rng.integers(36); // leaves half a 32-bit output in the buffer
  assert.equal(rng.getState().has_uint32, 1);
  const saved = JSON.parse(JSON.stringify(rng.getState()));
  const first = rng.choice(250, 100, { replace: false });
  const x = rng.random();
  assert.notDeepEqual(rng.getState(), saved);
  rng.setState(saved);
  assert.deepEqual(rng.getState(), saved);
  assert.deepEqual(rng.choice(250, 100, { replace: false }), first);
  assert.equal(rng.random(), x);
  // The getter returns a copy: mutating it does not touch the generator.
  const st = rng.getState();
  st.state.state = "0";
  assert.notEqual(rng.getState().state.state, "0");
  // numpy's dict form (ints) is accepted too.
  const other = new Generator(new PCG64(1));
  other.setState({
    ...saved,
    state: { state: BigInt(saved.state.state), inc: BigInt(saved.state.inc) },
  });
  assert.deepEqual(other.choice(250, 100, { replace: false }), first);
});

test("choice without replacement is a sample of distinct indices; k == n is a permutation", () => {
  const rng = defaultRng(3);
  for (const n of [1, 2, 5, 99, 100, 101, 250, 1000, 10001, 20000]) {
    const k = Math.min(100, n);
    const idx = rng.choice(n, k, { replace: false });
    assert.equal(idx.length, k);
    assert.equal(new Set(idx).size, k);
    assert.ok(idx.every((i) => Number.isInteger(i) && i >= 0 && i < n));
  }
  assert.deepEqual(
    rng.choice(100, 100, { replace: false }).sort((a, b) => a - b),
    Array.from({ length: 100 }, (_, i) => i),
  );
  assert.deepEqual(rng.choice(["a", "b", "c"], 3, { replace: false }).sort(), ["a", "b", "c"]);
});

test("invalid arguments throw as numpy's do", () => {
  const rng = defaultRng(0);
  assert.throws(() => rng.integers(0), RangeError);
  assert.throws(() => rng.integers(5, 5), RangeError);
  assert.throws(() => rng.integers(2 ** 60), RangeError);
  assert.throws(() => rng.integers(2.5), TypeError);
  assert.throws(() => rng.choice(3, 4, { replace: false }), RangeError);
  assert.throws(() => rng.choice(0, 1), RangeError);
  assert.throws(() => defaultRng(-1), RangeError);
  assert.throws(() => defaultRng(1.5), TypeError);
  assert.throws(() => defaultRng([1, -2]), RangeError);
  assert.throws(() => defaultRng("seed"), RangeError);
  assert.throws(() => defaultRng(undefined), TypeError);
  assert.throws(() => rng.setState({ bit_generator: "MT19937" }), TypeError);
  assert.throws(() => new SeedSequence(1).generateState(2, "float64"), RangeError);
});
