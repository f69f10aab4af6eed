// The static page's exercise checks (src/page/answers.js): reading what a reader types, and the
// verdicts, worded as normlab.exercises.verdict words them. The specs here have the shape of
// normlab.exercises.page_check's (tests/test_exercises.py checks that side).
import { test } from "node:test";
import assert from "node:assert/strict";
import { AnswerCheck, judge, parseNumber, parseNumbers } from "../src/page/answers.js";

const number = {
  label: "ex-a",
  kind: "number",
  answer: 1 / 3,
  tolerance: 1e-3,
  hint: "count.",
  prompt: "n",
};
const vector = {
  label: "ex-b",
  kind: "numbers",
  answer: [-8.16, 0, 12.68],
  tolerance: 1e-6,
  hint: "",
  prompt: "v",
};
const members = {
  label: "ex-c",
  kind: "set",
  answer: [20, 27, 34],
  tolerance: 0,
  hint: "look.",
  prompt: "s",
};
const choice = {
  label: "ex-d",
  kind: "choice",
  choices: [
    { text: "up", correct: false },
    { text: "down", correct: true },
  ],
  hint: "f < 0.",
  prompt: "Your answer",
};

test("numbers as readers type them", () => {
  assert.equal(parseNumber("0.25"), 0.25);
  assert.equal(parseNumber(" -1e-3 "), -0.001);
  assert.equal(parseNumber("1/4"), 0.25);
  assert.equal(parseNumber("+2"), 2);
  assert.equal(parseNumber(".5"), 0.5);
  for (const bad of ["", "abc", "1/0", "1/2/3", "0x10", "1,5", "Infinity", "2 3"])
    assert.ok(Number.isNaN(parseNumber(bad)), bad);
  assert.deepEqual(parseNumbers("[-8.16, 0, 12.68]"), [-8.16, 0, 12.68]);
  assert.deepEqual(parseNumbers("(3, 1)"), [3, 1]);
  assert.deepEqual(parseNumbers("{20 27; 34}"), [20, 27, 34]);
  assert.deepEqual(parseNumbers(""), []);
  assert.equal(parseNumbers("1, two"), null);
});

test("a number is right within the tolerance, as verdict() compares", () => {
  assert.deepEqual(judge(number, "0.333"), { state: "correct", message: "ex-a: correct." });
  assert.equal(judge(number, "1/3").state, "correct");
  assert.equal(judge(number, "0.3343").state, "correct"); // |0.3343 - 1/3| = 0.00097 <= 1e-3
  assert.deepEqual(judge(number, "0.335"), {
    state: "wrong",
    message: "ex-a: not quite (0.335). Hint: count.",
  });
  assert.equal(judge(number, "").state, "empty");
  assert.match(judge(number, "  ").message, /^ex-a: not answered yet/);
  assert.deepEqual(judge(number, "a third"), {
    state: "unreadable",
    message: 'ex-a: "a third" is not a number, e.g. 0.25 or 1/4.',
  });
});

test("numbers need the same count, each within the tolerance; a set the same members", () => {
  assert.equal(judge(vector, "-8.16, 0, 12.68").state, "correct");
  assert.equal(judge(vector, "-8.16, 0, 12.68001").state, "wrong"); // 1e-5 away: outside 1e-6
  assert.equal(judge(vector, "-8.16, 0").state, "wrong");
  assert.equal(judge(vector, "-6, 0, 8").message, "ex-b: not quite (-6, 0, 8)."); // no hint, none added
  assert.equal(judge(members, "34, 20, 27").state, "correct");
  assert.equal(judge(members, "20, 20, 27, 34").state, "correct"); // a set: repeats do not count
  assert.equal(judge(members, "20, 27").state, "wrong");
  assert.equal(judge(members, "20, 27, 34, 35").state, "wrong");
  assert.equal(judge(members, "20, x").state, "unreadable");
});

test("a choice is judged by the flag Python's verdict() gave it", () => {
  assert.deepEqual(judge(choice, 1), { state: "correct", message: "ex-d: correct." });
  assert.deepEqual(judge(choice, 0), {
    state: "wrong",
    message: "ex-d: not quite (up). Hint: f < 0.",
  });
  assert.equal(judge(choice, null).state, "empty");
  assert.equal(judge(choice, 5).state, "empty");
  assert.throws(() => judge({ ...number, kind: "essay" }, "x"), /unknown answer kind 'essay'/);
});

// A minimal DOM: enough of document for AnswerCheck (elements, attributes, children, events).
class Element {
  constructor(tag) {
    Object.assign(this, {
      tag,
      attrs: {},
      children: [],
      listeners: {},
      dataset: {},
      textContent: "",
    });
    this.classList = {
      add: (c) => (this.attrs.class = [this.attrs.class, c].filter(Boolean).join(" ")),
    };
  }
  setAttribute(k, v) {
    this.attrs[k] = String(v);
  }
  getAttribute(k) {
    return this.attrs[k] ?? null;
  }
  append(...xs) {
    this.children.push(...xs);
  }
  addEventListener(type, fn) {
    this.listeners[type] = fn;
  }
  get value() {
    return this._value ?? "";
  }
  set value(v) {
    this._value = v;
  }
  all() {
    return [this, ...this.children.flatMap((c) => (c instanceof Element ? c.all() : []))];
  }
}

function mount(spec) {
  globalThis.document = {
    createElement: (t) => new Element(t),
    createTextNode: (t) => ({ text: t }),
  };
  try {
    const root = new Element("div");
    return {
      root,
      view: new AnswerCheck(root, spec),
      find: (tag) => root.all().filter((e) => e.tag === tag),
    };
  } finally {
    delete globalThis.document;
  }
}

test("the form: a labelled input, a Check button, and the verdict in a polite live region", () => {
  const { root, view, find } = mount(number);
  const [input] = find("input"),
    [label] = find("label"),
    [button] = find("button"),
    [verdict] = find("p");
  assert.equal(label.getAttribute("for"), input.getAttribute("id"));
  assert.equal(label.textContent, "n");
  assert.equal(button.getAttribute("type"), "submit"); // Enter in the input checks too
  assert.equal(button.textContent, "Check");
  assert.equal(verdict.getAttribute("role"), "status");
  assert.equal(verdict.getAttribute("aria-live"), "polite");
  input.value = "0.335";
  let prevented = false;
  find("form")[0].listeners.submit({ preventDefault: () => (prevented = true) });
  assert.ok(prevented);
  assert.equal(verdict.textContent, "ex-a: not quite (0.335). Hint: count.");
  assert.equal(root.dataset.verdict, "wrong");
  input.value = "1/3";
  assert.equal(view.check(), "correct");
  assert.equal(verdict.textContent, "ex-a: correct.");
});

test("a choice is a fieldset of radios with a legend, one name, and labels tied to them", () => {
  const { view, find } = mount(choice);
  const radios = find("input");
  assert.equal(find("legend")[0].textContent, "Your answer");
  assert.deepEqual(
    radios.map((r) => r.getAttribute("type")),
    ["radio", "radio"],
  );
  assert.equal(new Set(radios.map((r) => r.getAttribute("name"))).size, 1);
  const labels = find("label");
  assert.deepEqual(
    labels.map((l) => l.getAttribute("for")),
    radios.map((r) => r.getAttribute("id")),
  );
  assert.equal(view.check(), "empty");
  radios[1].checked = true;
  assert.equal(view.check(), "correct");
});
