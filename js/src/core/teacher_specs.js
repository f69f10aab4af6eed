// Teachers as data: the registry of TeacherSpec (name, parameters, how to build one, label, colour).
// Mirrors normlab.core.teacher_specs one to one. A teacher is named by a string, and every consumer
// (the page's teacher menu, TeachingSession.runTeacher(n, p, NAME)) asks that name's spec. A name is
// - a registered teacher (register), or
// - a member of the mixture family, named by its P(instruct) p written as Python's f"{p:g}"
//   ("1", "0.5", "0"): demonstration with probability p, else evaluation (Fig. 2's mixtures).
// Only the "paper" preset is built here (the page's teachers; teachers.js has no "scripts" evaluator).
// normlab's learner-sensitive teacher ("sensitive") is not in teachers.js yet: it is listed in
// NOT_IN_JS, and asking for it is an error that says so (test/teacher_specs.test.js checks that
// every teacher normlab registers is registered here or listed there).

import { DemonstrationTeacher, EvaluativeTeacher, MixedTeacher } from "./teachers.js";

/** The family name of the mixtures (TeacherSpec.family). */
export const MIXTURE_FAMILY = "mixture";

/** normlab's registered teachers that this twin cannot build yet, with the reason. */
export const NOT_IN_JS = Object.freeze({
  sensitive:
    "the learner-sensitive teacher (normlab.core.teachers.LearnerSensitiveTeacher) is not " +
    "implemented in js/src/core/teachers.js yet; use it from Python (TeachingSession.run_teacher)",
});

const show = (x) => {
  const s = typeof x === "string" ? JSON.stringify(x) : String(x);
  return s.length <= 60 ? s : `${s.slice(0, 57)}...`;
};

/** Python's format(x, f".{precision}g") for a finite number (the mixtures' names and labels). */
export function formatG(x, precision = 6) {
  if (typeof x !== "number" || !Number.isFinite(x))
    throw new Error(`formatG takes a finite number, got ${show(x)}`);
  if (x === 0) return Object.is(x, -0) ? "-0" : "0";
  const [mantissa, e] = x.toExponential(precision - 1).split("e");
  const exp = Number(e);
  const strip = (s) => (s.includes(".") ? s.replace(/0+$/, "").replace(/\.$/, "") : s);
  if (exp < -4 || exp >= precision)
    return `${strip(mantissa)}e${exp < 0 ? "-" : "+"}${String(Math.abs(exp)).padStart(2, "0")}`;
  return strip(x.toFixed(Math.max(0, precision - 1 - exp)));
}

/** One parameter of a teacher: its name (an option of the teacher's class), default and meaning. */
export function parameter(name, defaultValue, doc = "") {
  return Object.freeze({ name, default: defaultValue, doc });
}

/**
 * A teacher as data (normlab's TeacherSpec): ``build(world, params) -> teacher`` makes a fresh
 * teacher for one run (params: every parameter, checked by ``check(params, prefix)`` if given);
 * label, colour (null for a mixture), shortLabel, dashed and parameters are how it is shown.
 */
export class TeacherSpec {
  constructor({
    name,
    build,
    label,
    colour = null,
    shortLabel = null,
    dashed = false,
    parameters = [],
    check = null,
    pInstruct = null,
    family = null,
    doc = "",
  }) {
    if (typeof name !== "string" || !name || name !== name.trim() || name.includes("/"))
      throw new Error(
        `a teacher's name must be a non-empty string without '/' or edge spaces, got ${show(name)}`,
      );
    if (typeof build !== "function")
      throw new Error(`teacher '${name}': build must be a function, got ${show(build)}`);
    const names = parameters.map((p) => p.name);
    if (new Set(names).size !== names.length)
      throw new Error(`teacher '${name}': parameters must not repeat a name, got ${names}`);
    Object.assign(this, { name, build, label, colour, shortLabel, dashed, check, pInstruct });
    Object.assign(this, { family, doc, parameters: Object.freeze([...parameters]) });
    Object.freeze(this);
  }

  /** The legend text under a title "A:E" (shortLabel, else label). */
  get legend() {
    return this.shortLabel ?? this.label;
  }

  /** Every parameter at its default: {name: default}. */
  defaults() {
    return Object.fromEntries(this.parameters.map((p) => [p.name, p.default]));
  }

  /** Every parameter, the defaults updated with ``changes``, checked; errors name ``prefix + name``. */
  params(changes = {}, prefix = "") {
    if (changes === null || typeof changes !== "object" || Array.isArray(changes))
      throw new Error(
        `${prefix || "parameters"} must be an object of parameters, got ${show(changes)}`,
      );
    const defaults = this.defaults();
    const unknown = Object.keys(changes).filter((k) => !(k in defaults));
    if (unknown.length) {
      const known = this.parameters.map((p) => p.name).join(", ") || "none";
      throw new Error(
        `teacher '${this.name}' has no parameter '${unknown[0]}' (its parameters: ${known})`,
      );
    }
    const out = { ...defaults, ...changes };
    return this.check === null ? out : { ...this.check(out, prefix) };
  }

  /** A fresh teacher for one run on ``world`` (``params``: changes from the defaults). */
  make(world, params = {}) {
    return this.build(world, this.params(params));
  }
}

const REGISTRY = new Map();

/** The P(instruct) of a mixture's name ("0.5" -> 0.5), null for any other string (Python's float()). */
export function mixtureP(name) {
  if (typeof name !== "string") return null;
  const s = name.trim().toLowerCase();
  if (!/^[+-]?(\d+\.?\d*|\.\d+)(e[+-]?\d+)?$/.test(s.replaceAll("_", ""))) return null;
  const p = Number(s.replaceAll("_", ""));
  return p >= 0 && p <= 1 ? p : null;
}

/** The name of the mixture that instructs with probability ``p``: Python's f"{p:g}". */
export function mixtureName(p) {
  if (typeof p !== "number" || !(p >= 0 && p <= 1))
    throw new Error(`P(instruct) must be a probability in [0, 1], got ${show(p)}`);
  return formatG(p);
}

/** The demonstrator and evaluator of the paper (normlab's paper_parts(world, "paper")). */
export function paperParts(world) {
  return [new DemonstrationTeacher(world), new EvaluativeTeacher(world)];
}

/** The spec of the mixture that instructs with probability ``p`` (a member of the mixture family). */
export function mixture(p) {
  const name = mixtureName(p);
  return new TeacherSpec({
    name,
    build: (world) => new MixedTeacher(...paperParts(world), p),
    label: `A:E = ${formatG(p)}:${formatG(1 - p, 1)}`,
    shortLabel: `${formatG(p)}:${formatG(1 - p, 1)}`,
    pInstruct: p,
    family: MIXTURE_FAMILY,
    doc: `demonstrates with probability ${formatG(p)}, else evaluates (Fig. 2)`,
  });
}

/** Add ``spec`` to the registry (once: a name may not be taken twice, nor be a P(instruct)); returns it. */
export function register(spec) {
  if (!(spec instanceof TeacherSpec))
    throw new Error(`register takes a TeacherSpec, got ${show(spec)}`);
  if (REGISTRY.has(spec.name))
    throw new Error(`a teacher named '${spec.name}' is registered already`);
  if (mixtureP(spec.name) !== null || spec.family !== null)
    throw new Error(
      `'${spec.name}' names a mixture (a P(instruct)); give a registered teacher another name`,
    );
  REGISTRY.set(spec.name, spec);
  return spec;
}

/** The registered teachers (not the mixture family), in the order of registration. */
export function registered() {
  return [...REGISTRY.values()];
}

/** The spec that ``name`` names: a registered teacher or a mixture (its P(instruct)). */
export function teacherSpec(name) {
  if (typeof name === "string" && REGISTRY.has(name)) return REGISTRY.get(name);
  if (typeof name === "string" && name in NOT_IN_JS)
    throw new Error(`teacher '${name}' cannot be built on this page: ${NOT_IN_JS[name]}`);
  const p = mixtureP(name);
  if (p !== null) return mixture(p);
  const known = [...REGISTRY.keys()].map((n) => `'${n}'`);
  throw new Error(
    `teacher must be a probability of instructing in [0, 1] (a mixture)` +
      `${known.length ? ` or one of ${known.join(", ")}` : ""}, got ${show(name)}`,
  );
}

// -- the registered teachers (normlab registers "sensitive" here: see NOT_IN_JS) -------------------
