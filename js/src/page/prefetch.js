// Steps computed ahead of their click. After a step, while the reader looks at the robot and
// chooses, the page computes the steps the next click may ask for (each instruct button's: the
// 100 gradient steps of an instruction are most of a click's time), each up to its commit
// (stepwise.js COMMIT), in short stretches between which the page draws and answers input. A
// click whose step is ready then only commits it; one whose step is under way continues it. The
// step is the session's own generator, made with the same arguments as the click's, so it is the
// same step to the last bit; it is taken only while session.unchangedSince(the token taken when it
// started) holds, else computed afresh.

import { COMMIT } from "./stepwise.js";

const clock = () => (typeof performance !== "undefined" ? performance.now() : Date.now());

/** Longest stretch of ahead-of-time work in one callback (ms): a click waits at most about this. */
export const AHEAD_SLICE_MS = 4;

/**
 * The default schedule: the first stretch after the next frame is painted (a click's own frame is
 * never delayed by it), then one stretch a task (setTimeout 0), so that input and frames run
 * between stretches and the work still goes on when the browser has no idle period to give (with
 * requestIdleCallback, a step begun after an evaluation was still not ready 1.5 s later).
 */
function defaultIdle(fn, first) {
  if (first && typeof requestAnimationFrame === "function") {
    let timer = null;
    const frame = requestAnimationFrame(() => {
      timer = setTimeout(fn, 0);
    });
    return () => {
      cancelAnimationFrame(frame);
      if (timer !== null) clearTimeout(timer);
    };
  }
  const timer = setTimeout(fn, 0);
  return () => clearTimeout(timer);
}

export class Prefetch {
  /**
   * ``idle(fn, first)`` schedules fn (the first stretch of a start() if ``first``) and returns a
   * cancel function (default: after the next frame, then a task each); ``sliceMs``: the longest
   * stretch of work per callback;
   * ``paused()``: true while nothing may be computed ahead (it waits for its next stretch).
   */
  constructor({ idle = defaultIdle, sliceMs = AHEAD_SLICE_MS, paused = () => false } = {}) {
    this.idle = idle;
    this.paused = paused; // while true (the page runs a job of its own), nothing is computed ahead
    this.sliceMs = sliceMs;
    this.entries = new Map(); // key -> {make, gen, ready}
    this.session = null;
    this.token = null;
    this.cancelIdle = null;
  }

  /** Whether steps for ``session`` as it is now are being (or were) computed ahead. */
  current(session) {
    return session === this.session && session.unchangedSince(this.token);
  }

  /**
   * Start computing ``candidates`` (key -> () => a stepwise step of ``session``, e.g.
   * ``() => session.instructing(a)``), in their order, in short stretches. Drops what was
   * computed before.
   */
  start(session, candidates) {
    this.cancel();
    this.session = session;
    this.token = session.token();
    for (const [key, make] of candidates) this.entries.set(key, { make, gen: null, ready: false });
    this.schedule(true);
  }

  /** Keys whose steps are computed up to their commit (for tests and benchmarks). */
  get readyKeys() {
    return [...this.entries].filter(([, e]) => e.ready).map(([k]) => k);
  }

  schedule(first = false) {
    if (this.cancelIdle === null && [...this.entries.values()].some((e) => !e.ready)) {
      this.cancelIdle = this.idle(() => {
        this.cancelIdle = null;
        this.work();
      }, first);
    }
  }

  /** One stretch: advance the first unfinished step until it is ready or the stretch is over. */
  work() {
    if (this.session === null || !this.current(this.session)) {
      this.cancel();
      return;
    }
    if (this.paused()) {
      this.schedule();
      return;
    }
    const t0 = clock();
    for (const [key, e] of this.entries) {
      if (e.ready) continue;
      try {
        if (e.gen === null) e.gen = e.make();
        for (;;) {
          const r = e.gen.next();
          if (r.done) throw new Error("a step ahead must stop at its commit (stepwise.js COMMIT)");
          if (r.value === COMMIT) {
            e.ready = true;
            break;
          }
          if (clock() - t0 >= this.sliceMs) break;
        }
      } catch {
        // the click will compute it and say what went wrong
        this.drop(key);
      }
      if (clock() - t0 >= this.sliceMs) break;
    }
    this.schedule();
  }

  /**
   * The step for ``key`` if it was started for this session and nothing changed since: a generator
   * that continues it (a ready one only commits). Everything else computed ahead is dropped:
   * whatever the click does, it changes the session. null: compute the step afresh.
   */
  take(session, key) {
    const e = this.entries.get(key);
    const valid = e && e.gen !== null && this.current(session);
    if (valid) this.entries.delete(key);
    this.cancel();
    if (!valid) return null;
    const gen = e.gen;
    return (function* rest() {
      try {
        for (;;) {
          const r = gen.next();
          if (r.done) return r.value;
          if (r.value !== COMMIT) yield r.value;
        }
      } finally {
        gen.return(undefined); // closed early (stop): the step's own finally blocks run
      }
    })();
  }

  drop(key) {
    const e = this.entries.get(key);
    this.entries.delete(key);
    if (e && e.gen) e.gen.return(undefined);
  }

  /** Stop and drop everything computed ahead (the session is never changed by it). */
  cancel() {
    if (this.cancelIdle !== null) this.cancelIdle();
    this.cancelIdle = null;
    for (const key of [...this.entries.keys()]) this.drop(key);
    this.session = null;
    this.token = null;
  }
}
