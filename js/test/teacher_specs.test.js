import { test } from "node:test";
import assert from "node:assert/strict";
import {
  formatG,
  mixture,
  MIXTURE_FAMILY,
  mixtureName,
  mixtureP,
  NOT_IN_JS,
  register,
  registered,
  TeacherSpec,
  teacherSpec,
} from "../src/core/teacher_specs.js";
import { TeachingSession } from "../src/core/session.js";
import { assertClose, vectors, Worst } from "./_vectors.js";

const V = vectors("teacher_specs");

/** A spec's data as the vectors hold it (normlab's field names). */
const asJson = (spec) => ({
  name: spec.name,
  label: spec.label,
  legend: spec.legend,
  colour: spec.colour,
  dashed: spec.dashed,
  p_instruct: spec.pInstruct,
  family: spec.family,
  doc: spec.doc,
  parameters: spec.parameters.map((p) => ({ name: p.name, default: p.default, doc: p.doc })),
  defaults: spec.defaults(),
});

test("every teacher normlab registers is registered here with the same data, or refused by name", () => {
  assert.equal(MIXTURE_FAMILY, V.mixture_family);
  const python = V.registered.map((s) => s.name);
  for (const s of V.registered) {
    if (s.name in NOT_IN_JS) {
      assert.throws(
        () => teacherSpec(s.name),
        (e) => e.message.includes(`'${s.name}'`) && e.message.includes("not implemented"),
      );
      assert.ok(
        !registered().some((r) => r.name === s.name),
        `${s.name} is refused and registered`,
      );
    } else {
      assert.deepEqual(asJson(teacherSpec(s.name)), s, s.name);
    }
  }
  assert.deepEqual(
    registered().map((s) => s.name),
    python.filter((n) => !(n in NOT_IN_JS)),
    "the registered teachers, in normlab's order",
  );
  for (const n of Object.keys(NOT_IN_JS))
    assert.ok(python.includes(n), `NOT_IN_JS lists '${n}', which normlab does not register`);
});

test("the mixture family: names (f'{p:g}'), labels and data are normlab's", () => {
  for (const m of V.mixtures) {
    const { p, ...data } = m;
    assert.deepEqual(asJson(mixture(p)), data, `p = ${p}`);
    assert.equal(mixtureName(p), m.name);
    assert.equal(mixtureP(m.name), Number(m.name));
    // a name is its own P(instruct), rounded to 6 digits as f"{p:g}" (as normlab's teacher_spec)
    assert.deepEqual(asJson(teacherSpec(m.name)), { ...data, p_instruct: Number(m.name) }, m.name);
  }
  assert.equal(formatG(1234567), "1.23457e+06");
  assert.equal(formatG(0.30000000000000004, 1), "0.3");
  for (const bad of ["1.5", "-0.1", "nan", "half", "", null, 3])
    assert.equal(mixtureP(bad), null, String(bad));
  assert.throws(() => mixtureName(1.5), /probability in \[0, 1\], got 1.5/);
});

test("a teacher run through the session (runTeacher(n, p, NAME)) is normlab's run_teacher", (t) => {
  const worst = new Worst();
  const { settings, n_steps: n } = V.run;
  let checked = 0;
  for (const run of V.runs) {
    const s = new TeachingSession({
      world: settings.world,
      seed: settings.seed,
      maxSteps: settings.max_steps,
    });
    if (run.teacher in NOT_IN_JS) {
      assert.throws(() => s.runTeacher(n, 0.5, run.teacher), /not implemented/);
      assert.equal(s.nSteps, 0, "a refused teacher takes no step");
      continue;
    }
    const steps = s.runTeacher(n, 0.5, run.teacher);
    assert.equal(steps.length, run.steps.length);
    steps.forEach((st, i) => {
      const e = run.steps[i];
      const at = `${run.teacher} step ${i + 1}`;
      assert.deepEqual(
        [st.state, st.proposal.action, st.kind, st.action, st.source],
        [e.state, e.proposal, e.kind, e.action, "teacher"],
        at,
      );
      if (e.value === null) assert.ok(Number.isNaN(st.value), at);
      else worst.add(assertClose([st.value], [e.value], `${at} value`));
      worst.add(assertClose(st.weights, e.weights, `${at} weights`));
      worst.add(
        assertClose([st.goalSuccess, st.violations], [e.goal_success, e.violations], `${at} m`),
      );
    });
    checked++;
  }
  assert.ok(checked >= 3, `only ${checked} teacher runs were compared`);
  t.diagnostic(`largest relative deviation ${worst.value.toExponential(2)}`);
});

test("the registry's checks name the bad value", () => {
  const build = () => null;
  assert.throws(() => new TeacherSpec({ name: " x", build, label: "x" }), /got " x"/);
  assert.throws(() => new TeacherSpec({ name: "x", build: 3, label: "x" }), /build must be/);
  assert.throws(
    () =>
      new TeacherSpec({ name: "x", build, label: "x", parameters: [{ name: "a" }, { name: "a" }] }),
    /must not repeat a name/,
  );
  assert.throws(() => register(mixture(0.5)), /names a mixture/);
  assert.throws(() => register({ name: "x" }), /register takes a TeacherSpec/);
  assert.throws(() => teacherSpec("nobody"), /a mixture.*got "nobody"/);
  const spec = new TeacherSpec({ name: "x", build, label: "x", parameters: [] });
  assert.throws(() => spec.params({ nope: 1 }), /has no parameter 'nope' \(its parameters: none\)/);
  assert.throws(() => new TeachingSession({ world: "3x3" }).runTeacher(1, 0.5, 7), /got 7/);
});
