// The exercise checks of a static page, without a kernel: an input (a number, numbers, a set) or radio
// buttons (a choice), a Check button, and the verdict in a polite live region. The spec comes from
// normlab.exercises.page_check (written into the page by book/_ext/book_static.py), the same Check
// that the notebook's check() uses: a choice arrives already judged by Python's verdict(), a number
// with its answer and tolerance, compared here as verdict() compares (same count, each within the
// tolerance; a set: the same members). The verdicts read as Python's.

const NUMBER = /^[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?$/i;

/** A number as a reader types it: "0.25", "-1e-3", "1/4", "+2". NaN if it is none. */
export function parseNumber(text) {
  const parts = String(text)
    .split("/")
    .map((p) => p.trim());
  if (parts.length > 2 || !parts.every((p) => NUMBER.test(p))) return NaN;
  const value = parts.length === 2 ? Number(parts[0]) / Number(parts[1]) : Number(parts[0]);
  return Number.isFinite(value) ? value : NaN;
}

/** Numbers separated by commas, spaces or semicolons, inside optional brackets: null if any is not a number. */
export function parseNumbers(text) {
  const inner = String(text)
    .trim()
    .replace(/^[[({]\s*|\s*[\])}]$/g, "");
  if (!inner) return [];
  const items = inner.split(/\s*[,;]\s*|\s+/).filter((x) => x !== "");
  const values = items.map(parseNumber);
  return values.some(Number.isNaN) ? null : values;
}

/** The kinds of answer normlab.exercises.page_check writes. */
export const KINDS = ["number", "numbers", "set", "choice"];

const within = (x, right, tolerance) => Math.abs(x - right) <= tolerance;

/**
 * The verdict on ``given`` (the text typed, or the index of the choice picked) for ``spec``:
 * {state: "correct" | "wrong" | "empty" | "unreadable", message}.
 */
export function judge(spec, given) {
  const { label, hint } = spec;
  if (!KINDS.includes(spec.kind)) throw new Error(`unknown answer kind '${spec.kind}'`);
  const wrong = (shown) => ({
    state: "wrong",
    message: `${label}: not quite (${shown}).` + (hint ? ` Hint: ${hint}` : ""),
  });
  const right = { state: "correct", message: `${label}: correct.` };
  if (spec.kind === "choice") {
    const choice = spec.choices[given];
    if (given === null || given === undefined || !choice)
      return { state: "empty", message: `${label}: not answered yet (pick one, then Check).` };
    return choice.correct ? right : wrong(choice.text);
  }
  const text = String(given ?? "").trim();
  if (!text)
    return { state: "empty", message: `${label}: not answered yet (type an answer, then Check).` };
  if (spec.kind === "number") {
    const x = parseNumber(text);
    if (Number.isNaN(x)) return unreadable(label, text, "a number, e.g. 0.25 or 1/4");
    return within(x, spec.answer, spec.tolerance) ? right : wrong(text);
  }
  const xs = parseNumbers(text);
  if (xs === null) return unreadable(label, text, "numbers separated by commas, e.g. 1, 2, 3");
  if (spec.kind === "numbers") {
    const ok =
      xs.length === spec.answer.length &&
      xs.every((x, i) => within(x, spec.answer[i], spec.tolerance));
    return ok ? right : wrong(text);
  }
  const mine = new Set(xs),
    theirs = new Set(spec.answer);
  const ok = mine.size === theirs.size && [...mine].every((x) => theirs.has(x));
  return ok ? right : wrong(text);
}

function unreadable(label, text, expected) {
  return { state: "unreadable", message: `${label}: "${text}" is not ${expected}.` };
}

let count = 0;

function el(tag, attrs = {}, text = "") {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text) e.textContent = text;
  return e;
}

/** The form of one exercise: a labelled input or radio group, a Check button, and a live verdict. */
export class AnswerCheck {
  constructor(root, spec) {
    this.spec = spec;
    this.root = root;
    const id = `nl-answer-${++count}`;
    root.classList.add("nl-answer");
    const form = el("form", { class: "nl-answer-form", novalidate: "" });
    if (spec.kind === "choice") {
      const group = el("fieldset", { class: "nl-answer-choices" });
      group.append(el("legend", {}, spec.prompt));
      this.radios = spec.choices.map((c, i) => {
        const radio = el("input", { type: "radio", name: id, value: String(i), id: `${id}-${i}` });
        const label = el("label", { for: `${id}-${i}`, class: "nl-answer-choice" });
        label.append(radio, document.createTextNode(` ${c.text}`));
        group.append(label);
        return radio;
      });
      form.append(group);
    } else {
      this.input = el("input", {
        type: "text",
        id,
        class: "nl-answer-input",
        autocomplete: "off",
        spellcheck: "false",
        inputmode: spec.kind === "number" ? "decimal" : "text",
      });
      form.append(el("label", { for: id }, spec.prompt), this.input);
    }
    this.button = el("button", { type: "submit", class: "nl-answer-button" }, "Check");
    form.append(this.button);
    this.verdict = el("p", { class: "nl-answer-verdict", role: "status", "aria-live": "polite" });
    form.addEventListener("submit", (e) => {
      e.preventDefault();
      this.check();
    });
    root.append(form, this.verdict);
  }

  /** What the reader gave: the text typed, or the index of the radio picked (null if none). */
  given() {
    if (!this.radios) return this.input.value;
    const picked = this.radios.findIndex((r) => r.checked);
    return picked < 0 ? null : picked;
  }

  check() {
    const { state, message } = judge(this.spec, this.given());
    this.verdict.textContent = message;
    this.root.dataset.verdict = state;
    return state;
  }
}
