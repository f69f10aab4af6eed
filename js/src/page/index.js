// The bundle's entry: mounts every explorable of a static book page.
// A page holds <div class="normlab-explorable" data-kind="panel|state|policy|answer" data-config="{...}">
// written by normlab.static (the text/html twin of a live ipywidgets view; "answer": an exercise's
// check, which book/_ext/book_static.py writes into the exercise). The bundle is one
// classic script (an IIFE; ES modules are blocked on file:// pages), loaded next to its data files.

import { StaticPanel } from "./panel.js";
import { PolicyExplorer, StateExplorer } from "./explorables.js";
import { AnswerCheck } from "./answers.js";
import { CSS } from "./css.js";

export { TeachingSession, sessionFromDict } from "../core/session.js";
export { StaticPanel } from "./panel.js";
export { PolicyExplorer, StateExplorer } from "./explorables.js";
export { AnswerCheck, judge } from "./answers.js";

const here =
  typeof document !== "undefined" && document.currentScript ? document.currentScript.src : "";
const KINDS = {
  panel: StaticPanel,
  state: StateExplorer,
  policy: PolicyExplorer,
  answer: AnswerCheck,
};

function loadScript(name) {
  return new Promise((resolve, reject) => {
    const s = document.createElement("script");
    s.src = new URL(name, here || document.baseURI).href;
    s.onload = resolve;
    s.onerror = () => reject(new Error(`could not load ${name}`));
    document.head.append(s);
  });
}

function injectCss() {
  if (document.getElementById("normlab-css")) return;
  const style = document.createElement("style");
  style.id = "normlab-css";
  style.textContent = CSS;
  document.head.append(style);
}

async function mount(root) {
  root.dataset.mounted = "pending";
  const config = JSON.parse(root.dataset.config || "{}");
  const kind = root.dataset.kind;
  if (!(kind in KINDS)) throw new Error(`unknown explorable kind '${kind}'`);
  if (kind === "panel" && config.figure2) {
    try {
      if (!window.NORMLAB_FIGURE2) await loadScript(config.figure2);
      config.figure2 = window.NORMLAB_FIGURE2 ?? null;
    } catch {
      config.figure2 = null; // the page works without the Figure 2 curves
    }
  }
  root.innerHTML = "";
  root.explorable = new KINDS[kind](root, config);
  root.dataset.mounted = "yes";
}

/** Mount every explorable on the page that is not mounted yet (safe to call twice). */
export function mountAll() {
  injectCss();
  for (const root of document.querySelectorAll(".normlab-explorable:not([data-mounted])")) {
    mount(root).catch((e) => {
      root.dataset.mounted = "failed";
      root.textContent = `This interactive view could not start: ${e.message}`;
    });
  }
}

if (typeof document !== "undefined") {
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", mountAll);
  else mountAll();
}
