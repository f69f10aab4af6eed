// numpy's default random generator, exactly: SeedSequence -> PCG64 (XSL-RR 128/64) -> Generator.
//
// A port of numpy 2.x (numpy/random/bit_generator.pyx, _pcg64.pyx, src/pcg64/pcg64.h,
// _generator.pyx, _bounded_integers.pyx.in, src/distributions/distributions.c) for the draws
// normlab makes: default_rng(seed), integers, random, choice and the bit generator's state.
// The same seed gives the same numbers as numpy, bit for bit; test/vectors/random.json holds
// numpy's own outputs and test/random.test.js checks them.
//
// The 128-bit LCG state is a BigInt; the output function and everything after it work on
// 32-bit words held in ordinary numbers, so the hot path (32-bit bounded draws) costs one
// BigInt multiply-add per two draws.

const MASK32 = 0xffffffff;
const TWO32 = 4294967296;
const TWO53 = 9007199254740992;
const MASK64N = (1n << 64n) - 1n;

// ---------------------------------------------------------------------------------------------
// SeedSequence (numpy/random/bit_generator.pyx)

const DEFAULT_POOL_SIZE = 4;
const INIT_A = 0x43b0d7e5;
const MULT_A = 0x931e8875;
const INIT_B = 0x8b51f9dd;
const MULT_B = 0x58f38ded;
const MIX_MULT_L = 0xca01f9dd;
const MIX_MULT_R = 0x4973f715;
const XSHIFT = 16;

/** A non-negative integer given as a number, BigInt or string ("0x..." hex or decimal), as a BigInt. */
function toBigIntSeed(x) {
  if (typeof x === "bigint") {
    if (x < 0n) throw new RangeError("expected non-negative integer");
    return x;
  }
  if (typeof x === "number") {
    if (!Number.isInteger(x)) throw new TypeError("seed must be integer");
    if (x < 0) throw new RangeError("expected non-negative integer");
    return BigInt(x);
  }
  if (typeof x === "string") {
    // numpy: "0x..." is hex; a string starting with a decimal digit is parsed by int().
    if (x.startsWith("0x") && /^0x[0-9a-fA-F]+$/.test(x)) return BigInt(x);
    if (/^[0-9]+$/.test(x)) return BigInt(x);
    throw new RangeError(`unrecognized seed string ${JSON.stringify(x)}`);
  }
  throw new TypeError(`seed must be a non-negative integer or a sequence of them, got ${typeof x}`);
}

/**
 * Mirrors numpy.random.bit_generator._coerce_to_uint32_array: an integer becomes its 32-bit
 * words, lowest first (0 becomes [0]); a sequence (nested or not) becomes the concatenation of
 * its elements' words. Integers may be numbers, BigInts or strings ("0x..." hex or decimal).
 * @param {number|bigint|string|Array} x
 * @returns {number[]} uint32 words
 */
export function coerceToUint32Array(x) {
  if (x instanceof Uint32Array) return Array.from(x);
  if (Array.isArray(x) || ArrayBuffer.isView(x)) {
    const out = [];
    for (const v of x) for (const w of coerceToUint32Array(v)) out.push(w);
    return out;
  }
  let n = toBigIntSeed(x);
  if (n === 0n) return [0];
  const words = [];
  while (n > 0n) {
    words.push(Number(n & 0xffffffffn));
    n >>= 32n;
  }
  return words;
}

function hashmix(value, hc) {
  // hc is a one-element Uint32Array: the multiplier changes as we go (in-out, as in numpy)
  value = (value ^ hc[0]) >>> 0;
  hc[0] = Math.imul(hc[0], MULT_A);
  value = Math.imul(value, hc[0]) >>> 0;
  return (value ^ (value >>> XSHIFT)) >>> 0;
}

function mix(x, y) {
  const result = (Math.imul(MIX_MULT_L, x) - Math.imul(MIX_MULT_R, y)) >>> 0;
  return (result ^ (result >>> XSHIFT)) >>> 0;
}

/**
 * Mirrors numpy.random.SeedSequence (entropy mixing into a pool of 32-bit words, and
 * generate_state). Only explicit entropy is supported (no OS entropy: a page must be
 * reproducible).
 */
export class SeedSequence {
  /**
   * Mirrors SeedSequence(entropy, *, spawn_key=(), pool_size=4).
   * @param {number|bigint|string|Array} entropy non-negative integer(s)
   * @param {{spawnKey?: Array, poolSize?: number}} [options]
   */
  constructor(entropy, { spawnKey = [], poolSize = DEFAULT_POOL_SIZE } = {}) {
    if (entropy === undefined || entropy === null) {
      throw new TypeError("SeedSequence needs explicit entropy (an integer or a list of integers)");
    }
    if (!Number.isInteger(poolSize) || poolSize < DEFAULT_POOL_SIZE) {
      throw new RangeError(`The size of the entropy pool should be at least ${DEFAULT_POOL_SIZE}`);
    }
    this.entropy = entropy;
    this.spawnKey = Array.from(spawnKey);
    this.poolSize = poolSize;
    this.pool = new Uint32Array(poolSize);
    this._mixEntropy(this.pool, this.assembledEntropy());
  }

  /**
   * Mirrors SeedSequence.get_assembled_entropy: run entropy (zero-padded to the pool size when
   * there is a spawn key) followed by the spawn key, as uint32 words.
   * @returns {number[]}
   */
  assembledEntropy() {
    const run = coerceToUint32Array(this.entropy);
    const spawn = coerceToUint32Array(this.spawnKey);
    if (spawn.length > 0 && run.length < this.poolSize) {
      while (run.length < this.poolSize) run.push(0);
    }
    return run.concat(spawn);
  }

  _mixEntropy(mixer, entropy) {
    const hc = new Uint32Array([INIT_A]);
    const n = mixer.length;
    for (let i = 0; i < n; i++) {
      mixer[i] = hashmix(i < entropy.length ? entropy[i] : 0, hc);
    }
    for (let src = 0; src < n; src++) {
      for (let dst = 0; dst < n; dst++) {
        if (src !== dst) mixer[dst] = mix(mixer[dst], hashmix(mixer[src], hc));
      }
    }
    for (let src = n; src < entropy.length; src++) {
      for (let dst = 0; dst < n; dst++) mixer[dst] = mix(mixer[dst], hashmix(entropy[src], hc));
    }
  }

  /**
   * Mirrors SeedSequence.generate_state(n_words, dtype).
   * @param {number} nWords
   * @param {"uint32"|"uint64"} [dtype="uint32"]
   * @returns {Uint32Array|BigUint64Array} for uint64, each word is two uint32 words, low first
   */
  generateState(nWords, dtype = "uint32") {
    let n32;
    if (dtype === "uint32") n32 = nWords;
    else if (dtype === "uint64") n32 = 2 * nWords;
    else throw new RangeError("only support uint32 or uint64");
    const state = new Uint32Array(n32);
    let hashConst = INIT_B;
    for (let i = 0; i < n32; i++) {
      let v = (this.pool[i % this.poolSize] ^ hashConst) >>> 0;
      hashConst = Math.imul(hashConst, MULT_B) >>> 0;
      v = Math.imul(v, hashConst) >>> 0;
      state[i] = (v ^ (v >>> XSHIFT)) >>> 0;
    }
    if (dtype === "uint32") return state;
    const out = new BigUint64Array(nWords);
    for (let i = 0; i < nWords; i++)
      out[i] = (BigInt(state[2 * i + 1]) << 32n) | BigInt(state[2 * i]);
    return out;
  }
}

// ---------------------------------------------------------------------------------------------
// PCG64 (numpy/random/_pcg64.pyx, src/pcg64/pcg64.h): 128-bit LCG, XSL-RR 128/64 output.

const MASK128N = (1n << 128n) - 1n;
const PCG_MULT = (2549297995355413924n << 64n) + 4865540595714422341n;

// Scratch for splitting the 128-bit state into 32-bit words (W0 lowest), whatever the
// platform's byte order.
const SPLIT64 = new BigUint64Array(2);
const SPLIT32 = new Uint32Array(SPLIT64.buffer);
const LITTLE_ENDIAN = new Uint8Array(new Uint32Array([1]).buffer)[0] === 1;
const [W0, W1, W2, W3] = LITTLE_ENDIAN ? [0, 1, 2, 3] : [1, 0, 3, 2];

function parseUint(value, bits, name) {
  let v;
  try {
    v = BigInt(value);
  } catch {
    throw new TypeError(`${name} must be an integer, got ${JSON.stringify(value)}`);
  }
  if (v < 0n || v >> BigInt(bits) !== 0n) throw new RangeError(`${name} must fit in uint${bits}`);
  return v;
}

/**
 * Mirrors numpy.random.PCG64: the bit generator of default_rng. Keeps, as numpy does, half of a
 * 64-bit output for the next 32-bit request (has_uint32 / uinteger).
 */
export class PCG64 {
  /**
   * Mirrors PCG64(seed): the state comes from SeedSequence(seed).generate_state(4, uint64)
   * through pcg_setseq_128_srandom_r (state from words 0-1, increment from words 2-3).
   * @param {SeedSequence|number|bigint|string|Array} seed
   */
  constructor(seed) {
    this.seedSeq = seed instanceof SeedSequence ? seed : new SeedSequence(seed);
    const val = this.seedSeq.generateState(4, "uint64");
    this._seed((val[0] << 64n) | val[1], (val[2] << 64n) | val[3]);
    this._hasUint32 = false;
    this._uinteger = 0;
    this._lo = 0; // the latest 64-bit output, as two uint32 halves
    this._hi = 0;
  }

  _seed(initstate, initseq) {
    // pcg_setseq_128_srandom_r
    this._inc = ((initseq << 1n) | 1n) & MASK128N;
    this._state = 0n;
    this._state = (this._state * PCG_MULT + this._inc) & MASK128N;
    this._state = (this._state + initstate) & MASK128N;
    this._state = (this._state * PCG_MULT + this._inc) & MASK128N;
  }

  /** One LCG step, then XSL-RR of the new state into this._hi:this._lo. */
  _next() {
    const s = BigInt.asUintN(128, this._state * PCG_MULT + this._inc);
    this._state = s;
    // Split s into 32-bit words without more BigInt arithmetic: a BigUint64Array stores a
    // BigInt modulo 2**64, and a Uint32Array over the same bytes reads its halves.
    SPLIT64[0] = s;
    SPLIT64[1] = s >> 64n;
    const xl = (SPLIT32[W0] ^ SPLIT32[W2]) >>> 0; // x = high64 ^ low64
    const xh = (SPLIT32[W1] ^ SPLIT32[W3]) >>> 0;
    let rot = SPLIT32[W3] >>> 26; // state >> 122
    // rotate the 64-bit value (xh:xl) right by rot
    let h = xh;
    let l = xl;
    if (rot >= 32) {
      h = xl;
      l = xh;
      rot -= 32;
    }
    if (rot > 0) {
      const nh = ((h >>> rot) | (l << (32 - rot))) >>> 0;
      const nl = ((l >>> rot) | (h << (32 - rot))) >>> 0;
      h = nh;
      l = nl;
    }
    this._hi = h;
    this._lo = l;
  }

  /**
   * Mirrors next_uint64 (pcg64_next64); also what PCG64.random_raw() returns.
   * @returns {bigint}
   */
  nextUint64() {
    this._next();
    return (BigInt(this._hi) << 32n) | BigInt(this._lo);
  }

  /**
   * Mirrors next_uint32 (pcg64_next32): the low half of a fresh 64-bit output, keeping the high
   * half for the next call.
   * @returns {number}
   */
  nextUint32() {
    if (this._hasUint32) {
      this._hasUint32 = false;
      return this._uinteger;
    }
    this._next();
    this._hasUint32 = true;
    this._uinteger = this._hi;
    return this._lo;
  }

  /**
   * Mirrors next_double (pcg64_next_double): (next_uint64 >> 11) * 2**-53. Leaves the 32-bit
   * buffer alone.
   * @returns {number} in [0, 1)
   */
  nextDouble() {
    this._next();
    return (this._hi * 2097152 + (this._lo >>> 11)) / TWO53;
  }

  /**
   * Mirrors PCG64.random_raw(size): raw 64-bit outputs (the 32-bit buffer is left alone).
   * @param {number} [size] omitted: one value
   * @returns {bigint|bigint[]}
   */
  randomRaw(size) {
    if (size === undefined) return this.nextUint64();
    const out = new Array(size);
    for (let i = 0; i < size; i++) out[i] = this.nextUint64();
    return out;
  }

  /**
   * Mirrors the PCG64.state getter: a plain, JSON-able object shaped like numpy's dict, with
   * the 128-bit integers as decimal strings.
   * @returns {{bit_generator: "PCG64", state: {state: string, inc: string}, has_uint32: number, uinteger: number}}
   */
  get state() {
    return {
      bit_generator: "PCG64",
      state: { state: this._state.toString(), inc: this._inc.toString() },
      has_uint32: this._hasUint32 ? 1 : 0,
      uinteger: this._uinteger,
    };
  }

  /**
   * Mirrors the PCG64.state setter: restores a state from the getter (or from numpy's dict,
   * with state and inc as numbers, BigInts or decimal strings).
   */
  set state(value) {
    if (value === null || typeof value !== "object" || value.bit_generator !== "PCG64") {
      throw new TypeError("state must be a PCG64 state object");
    }
    const inner = value.state;
    if (inner === null || typeof inner !== "object")
      throw new TypeError("state.state must be an object");
    const s = parseUint(inner.state, 128, "state.state.state");
    const inc = parseUint(inner.inc, 128, "state.state.inc");
    const u = parseUint(value.uinteger ?? 0, 32, "state.uinteger");
    this._state = s;
    this._inc = inc;
    this._hasUint32 = Boolean(Number(value.has_uint32));
    this._uinteger = Number(u);
  }
}

// ---------------------------------------------------------------------------------------------
// Bounded integers (src/distributions/distributions.c) and Generator (_generator.pyx).

/** Smallest 2**m - 1 >= maxVal (numpy's _gen_mask / gen_mask). */
function genMask(maxVal) {
  let mask = 0;
  while (mask < maxVal) mask = mask * 2 + 1;
  return mask;
}

/**
 * buffered_bounded_lemire_uint32: a uniform integer in [0, rng], 0 < rng < 2**32 - 1, from the
 * generator's (buffered) 32-bit outputs. m = u32 * (rng + 1) is up to 64 bits: computed exactly
 * in two parts with ordinary numbers.
 */
function lemire32(bg, rng) {
  const rngExcl = rng + 1;
  const bh = Math.floor(rngExcl / 65536); // rngExcl = bh * 2**16 + bl
  const bl = rngExcl % 65536;
  let u = bg.nextUint32();
  // u * rngExcl = u * bh * 2**16 + u * bl; each product < 2**48
  let p = u * bh;
  let t = (p % 65536) * 65536 + u * bl;
  let leftover = t % TWO32;
  if (leftover < rngExcl) {
    const threshold = (MASK32 - rng) % rngExcl;
    while (leftover < threshold) {
      u = bg.nextUint32();
      p = u * bh;
      t = (p % 65536) * 65536 + u * bl;
      leftover = t % TWO32;
    }
  }
  return Math.floor(p / 65536) + Math.floor(t / TWO32);
}

/** bounded_lemire_uint64: a uniform integer in [0, rng] (BigInt), 2**32 - 1 < rng < 2**64 - 1. */
function lemire64(bg, rng) {
  const rngExcl = rng + 1n;
  let m = bg.nextUint64() * rngExcl;
  let leftover = m & MASK64N;
  if (leftover < rngExcl) {
    const threshold = (MASK64N - rng) % rngExcl;
    while (leftover < threshold) {
      m = bg.nextUint64() * rngExcl;
      leftover = m & MASK64N;
    }
  }
  return m >> 64n;
}

/**
 * random_bounded_uint64(state, 0, rng, 0, use_masked=false) for 0 <= rng < 2**53, as a number;
 * also random_bounded_uint64_fill for one value (the same draws).
 */
function boundedUint64(bg, rng) {
  if (rng === 0) return 0;
  if (rng <= MASK32) {
    if (rng === MASK32) return bg.nextUint32();
    return lemire32(bg, rng);
  }
  return Number(lemire64(bg, BigInt(rng)));
}

function checkSize(size, name = "size") {
  if (!Number.isSafeInteger(size) || size < 0) {
    throw new RangeError(`${name} must be a non-negative integer, got ${size}`);
  }
}

/**
 * Mirrors numpy.random.Generator (the methods normlab uses), over a PCG64.
 */
export class Generator {
  /**
   * Mirrors Generator(bit_generator).
   * @param {PCG64} bitGenerator
   */
  constructor(bitGenerator) {
    this.bitGenerator = bitGenerator;
  }

  /**
   * Mirrors Generator.integers(low, high=None, size=None) with dtype=int64, endpoint=False:
   * integers in [low, high) (or [0, low) when high is omitted). Ranges up to 2**32 use the
   * buffered 32-bit outputs (Lemire); wider ranges 64-bit ones. Bounds must be integers with
   * low, high - 1 and high - 1 - low within +-(2**53 - 1).
   * @param {number} low
   * @param {number} [high]
   * @param {number} [size] omitted: one number; otherwise an array of that length
   * @returns {number|number[]}
   */
  integers(low, high, size) {
    if (high === undefined || high === null) {
      high = low;
      low = 0;
    }
    if (!Number.isInteger(low) || !Number.isInteger(high))
      throw new TypeError("low and high must be integers");
    const hi = high - 1; // numpy draws on the closed interval [low, high - 1]
    if (low > hi) throw new RangeError("low >= high");
    const rng = hi - low;
    if (!Number.isSafeInteger(low) || !Number.isSafeInteger(hi) || !Number.isSafeInteger(rng)) {
      throw new RangeError("integers: bounds beyond 2**53 are not supported");
    }
    const bg = this.bitGenerator;
    if (size === undefined || size === null) return low + boundedUint64(bg, rng);
    checkSize(size);
    const out = new Array(size);
    for (let i = 0; i < size; i++) out[i] = low + boundedUint64(bg, rng);
    return out;
  }

  /**
   * Mirrors Generator.random(size=None) (float64): (next_uint64 >> 11) * 2**-53.
   * @param {number} [size] omitted: one number; otherwise a Float64Array
   * @returns {number|Float64Array}
   */
  random(size) {
    const bg = this.bitGenerator;
    if (size === undefined || size === null) return bg.nextDouble();
    checkSize(size);
    const out = new Float64Array(size);
    for (let i = 0; i < size; i++) out[i] = bg.nextDouble();
    return out;
  }

  /**
   * Mirrors Generator.choice(a, size=None, replace=True, p=None, axis=0, shuffle=True) for a
   * uniform p. Without replacement: Floyd's algorithm with a hash set, or for a population
   * over 10000 with size > pop // 50 (// 20 with shuffle=false) a partial Fisher-Yates of the
   * tail; then (Floyd, shuffle=true) _shuffle_int of the sample.
   * @param {number|Array} a population size, or an array to sample from (axis 0)
   * @param {number} [size] omitted: one value; otherwise an array of that length
   * @param {{replace?: boolean, shuffle?: boolean}} [options] replace defaults to true, as numpy
   * @returns {number|number[]|*}
   */
  choice(a, size, { replace = true, shuffle = true } = {}) {
    const isArray = Array.isArray(a) || ArrayBuffer.isView(a);
    let popSize;
    const isScalar = size === undefined || size === null;
    const n = isScalar ? 1 : size;
    checkSize(n);
    if (isArray) {
      popSize = a.length;
      if (popSize === 0 && n !== 0)
        throw new RangeError("a cannot be empty unless no samples are taken");
    } else {
      if (!Number.isSafeInteger(a)) throw new TypeError("a must be a sequence or an integer");
      popSize = a;
      if (popSize <= 0 && n !== 0)
        throw new RangeError("a must be a positive integer unless no samples are taken");
    }
    let idx;
    if (replace) {
      idx = n === 0 ? [] : this.integers(0, popSize, n);
    } else {
      if (n > popSize)
        throw new RangeError("Cannot take a larger sample than population when replace is False");
      idx = this._sampleWithoutReplacement(popSize, n, shuffle);
    }
    if (isScalar) return isArray ? a[idx[0]] : idx[0];
    return isArray ? idx.map((i) => a[i]) : idx;
  }

  _sampleWithoutReplacement(popSize, size, shuffle) {
    const bg = this.bitGenerator;
    const cutoff = shuffle ? 50 : 20;
    if (popSize > 10000 && size > Math.floor(popSize / cutoff)) {
      // Tail shuffle: a partial Fisher-Yates of arange(pop_size), keeping the last `size`.
      const data = new Float64Array(popSize);
      for (let i = 0; i < popSize; i++) data[i] = i;
      shuffleInt(bg, popSize, Math.max(popSize - size, 1), data);
      return Array.from(data.subarray(popSize - size));
    }
    // Floyd's algorithm, with numpy's open-addressing hash set (empty = -1).
    const idx = new Array(size);
    const mask = genMask(Math.floor(1.2 * size));
    const hashSet = new Float64Array(mask + 1).fill(-1);
    for (let j = popSize - size; j < popSize; j++) {
      const val = boundedUint64(bg, j);
      let loc = val & mask; // exact: & keeps val's low 32 bits and mask < 2**31 (size < 1.7e9)
      while (hashSet[loc] !== -1 && hashSet[loc] !== val) loc = (loc + 1) & mask;
      if (hashSet[loc] === -1) {
        hashSet[loc] = val;
        idx[j - popSize + size] = val;
      } else {
        loc = j & mask;
        while (hashSet[loc] !== -1) loc = (loc + 1) & mask;
        hashSet[loc] = j;
        idx[j - popSize + size] = j;
      }
    }
    if (shuffle) shuffleInt(bg, size, 1, idx);
    return idx;
  }

  /**
   * The bit generator's state (Generator.bit_generator.state), JSON-able.
   * @returns {object}
   */
  getState() {
    return this.bitGenerator.state;
  }

  /**
   * Restores a state from getState() (Generator.bit_generator.state = ...), e.g. to undo a draw.
   * @param {object} state
   */
  setState(state) {
    this.bitGenerator.state = state;
  }
}

/** _shuffle_int: swaps data[i] with data[random_bounded_uint64(0, i)] for i = n-1 down to first. */
function shuffleInt(bg, n, first, data) {
  for (let i = n - 1; i >= first; i--) {
    const j = boundedUint64(bg, i);
    const tmp = data[j];
    data[j] = data[i];
    data[i] = tmp;
  }
}

/**
 * Mirrors numpy.random.default_rng(seed): Generator(PCG64(SeedSequence(seed))).
 * @param {number|bigint|string|Array|SeedSequence} seed a non-negative integer, or a list of
 *   them such as [seed, 1, episode]; numbers must be exact integers (use BigInt or a decimal
 *   string beyond 2**53)
 * @returns {Generator}
 */
export function defaultRng(seed) {
  if (seed instanceof Generator) return seed;
  if (seed instanceof PCG64) return new Generator(seed);
  return new Generator(new PCG64(seed));
}
