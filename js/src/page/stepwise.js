// Long computations written once, run two ways. A stepwise computation is a generator that
// yields the work it has just done (in cell sweeps, as session_limits.replayWork counts them) and
// returns its result. drain() runs it to the end at once (the synchronous API of session.js);
// runSliced() runs it in slices between which the page draws and answers input (panel.js).
// Stopping a sliced run calls the generator's return(), so its `finally` blocks put back what
// they must; whatever a computation commits, it commits after its last yield.

/**
 * What a step made to be computed ahead of its click (session.js instructing(..., {ahead: true}))
 * yields last, once everything is computed and only its commit is left: it waits there for the
 * click (prefetch.js). It counts no work; no other step yields it.
 */
export const COMMIT = Symbol("commit");

/** Longest slice of work between two chances for the page to draw (ms). */
export const SLICE_MS = 40;

const clock = () => (typeof performance !== "undefined" ? performance.now() : Date.now());

/** Run a stepwise computation to its end now and return its result. */
export function drain(gen) {
  for (;;) {
    const r = gen.next();
    if (r.done) return r.value;
  }
}

/**
 * Run ``gen`` in slices of about ``sliceMs`` (each slice ends at the first yield past it): the
 * first at once if ``now`` (a short computation is then over when this returns), each further one
 * in its own task (``schedule``, default setTimeout 0), so that the page draws and answers input
 * between them.
 * onSlice(work) after every slice but the last, with the work done so far. Returns
 * ``{result, stop}``: result resolves to ``{done: true, value, work}`` at the end, or to
 * ``{done: false, work}`` once stop() is called (the generator is closed at once); it rejects
 * with the error the computation (or onSlice) threw.
 */
export function runSliced(
  gen,
  { sliceMs = SLICE_MS, onSlice = null, schedule = (fn) => setTimeout(fn, 0), now = true } = {},
) {
  let over = false,
    work = 0,
    settle;
  const result = new Promise((resolve, reject) => {
    settle = { resolve, reject };
  });
  const finish = (how, value) => {
    over = true;
    if (how === "reject") settle.reject(value);
    else settle.resolve(value);
  };
  const slice = () => {
    if (over) return;
    const t0 = clock();
    try {
      for (;;) {
        const r = gen.next();
        if (r.done) {
          finish("resolve", { done: true, value: r.value, work });
          return;
        }
        work += typeof r.value === "number" ? r.value : 0;
        if (clock() - t0 >= sliceMs) break;
      }
      if (onSlice) onSlice(work);
    } catch (e) {
      finish("reject", e);
      return;
    }
    schedule(slice);
  };
  const stop = () => {
    if (over) return;
    over = true;
    gen.return(undefined);
    settle.resolve({ done: false, work });
  };
  if (now) slice();
  else schedule(slice);
  return { result, stop };
}
