// How close two floating-point results must be to mean the same thing on two machines: the
// mirror of normlab.base.tolerance. close(a, b, tol) <=> |a - b| <= tol * max(1, |a|, |b|);
// NaN only equals NaN, an infinity only itself, tol 0 is bit for bit.

/** Results regenerated from the same inputs on another machine (vectors, generated files). */
export const VECTOR_TOLERANCE = 1e-12;
/** Numbers recomputed along a chain of steps (session replay) and notebook outputs. */
export const REPLAY_TOLERANCE = 1e-9;

export function close(a, b, tol) {
  if (Number.isNaN(a) || Number.isNaN(b)) return Number.isNaN(a) && Number.isNaN(b);
  if (a === b) return true;
  if (tol === 0 || !Number.isFinite(a) || !Number.isFinite(b)) return false;
  return Math.abs(a - b) <= tol * Math.max(1, Math.abs(a), Math.abs(b));
}
