/* The normlab book's own JavaScript (html_js_files in _config.yml), on top of sphinx-book-theme 1.3
   and pydata-sphinx-theme. It repairs what the theme's controls get wrong for assistive technology
   and marks the boxes that scroll sideways; tests/browser/test_book_pages.py audits the result
   with axe-core at 1280 and 390 px. Markup the build writes (myst-nb's "Show code cell source"
   summaries, the references' list) is repaired at build time instead, in book/_ext/book_static.py. */
(() => {
  "use strict";

  /* The colour-mode button: its aria-label says "Color mode", but the icon inside it carries a
     title ("Light", "Dark", "System Settings") that Font Awesome turns into an SVG <title>, so the
     button's content names it differently from its label (axe: label-content-name-mismatch). The
     icons are decorative; the label names the button and the current mode. */
  const MODE_NAMES = { light: "light", dark: "dark", auto: "system setting" };

  function quietIcons(button) {
    button.querySelectorAll("i[title]").forEach((i) => i.removeAttribute("title"));
    button.querySelectorAll("svg").forEach((svg) => {
      svg.querySelectorAll("title").forEach((t) => t.remove());
      svg.removeAttribute("aria-labelledby");
      svg.removeAttribute("role");
      svg.setAttribute("aria-hidden", "true");
      svg.setAttribute("focusable", "false");
    });
  }

  function labelModeButtons() {
    const mode = document.documentElement.dataset.mode || "auto";
    document.querySelectorAll(".theme-switch-button").forEach((button) => {
      quietIcons(button);
      const label = `Color mode: ${MODE_NAMES[mode] || mode}`;
      if (button.getAttribute("aria-label") !== label) button.setAttribute("aria-label", label);
    });
  }

  /* The search field shows "Search Ctrl+K" but is labelled "Search": without the aria-label its
     name is what it shows (the magnifier icon is aria-hidden). The icon-only search button in the
     header keeps its label. */
  function nameSearchFields() {
    document
      .querySelectorAll("button.search-button-field[aria-label]")
      .forEach((b) => b.removeAttribute("aria-label"));
  }

  /* sphinx-togglebutton's buttons (the folded solutions) say "Toggle hidden content" to a screen
     reader while they show "Click to show" / "Click to hide" on a wide screen (CSS content from
     data-toggle-hint) and only a chevron on a phone. Their name becomes what they show and which
     box they open ("Click to show: Solution to Exercise 1.1"); aria-expanded tells the state. */
  function nameToggleButtons() {
    document.querySelectorAll("button.toggle-button").forEach((b) => {
      const box = b.dataset.target && document.getElementById(b.dataset.target);
      const title = box && box.querySelector(".admonition-title");
      const what = title ? title.textContent.replace(/\s+/g, " ").trim() : "";
      const hint = b.dataset.toggleHint || "Click to show";
      const label = what ? `${hint}: ${what}` : hint;
      if (b.getAttribute("aria-label") !== label) b.setAttribute("aria-label", label);
      if (box && b.getAttribute("aria-controls") !== box.id)
        b.setAttribute("aria-controls", box.id);
    });
  }

  /* Boxes of the article that scroll sideways on a narrow screen: a figure kept at its laptop size
     (normlab-book.css), a table, a printed table, the teaching panel's tables. A box that scrolls
     gets a tab stop (a keyboard user scrolls it with the arrow keys: axe's
     scrollable-region-focusable), a name that says what it holds, and a visible cue below it. */
  const SCROLL_BOXES = [
    "main div.cell_output:has(img)",
    "main article p:has(> img)",
    "main .pst-scrollable-table-container",
    "main div.cell_output div.output:has(> table)",
    "main div.cell_output div.output.text_html:has(table)",
    "main .nl-table-wrap",
    "main div.cell_output pre",
  ].join(", ");
  const CUE = "nl-scroll-cue";

  function describe(box, direction) {
    const img = box.querySelector("img");
    if (img) {
      const alt = (img.getAttribute("alt") || "").trim();
      const short = alt.split(/(?<=[.:])\s/)[0].slice(0, 120);
      return { kind: "figure", label: `Figure, scrolls ${direction}${short ? `: ${short}` : ""}` };
    }
    if (box.tagName === "PRE")
      return { kind: "output", label: `Printed output, scrolls ${direction}` };
    const table = box.querySelector("table");
    const caption = table && table.querySelector("caption");
    const head =
      table && [...table.querySelectorAll("th")].map((th) => th.textContent.trim()).filter(Boolean);
    const what = caption
      ? caption.textContent.trim()
      : head && head.length
        ? `columns ${head.slice(0, 4).join(", ")}${head.length > 4 ? ", ..." : ""}`
        : "";
    return { kind: "table", label: `Table, scrolls ${direction}${what ? `: ${what}` : ""}` };
  }

  function markScrollBoxes() {
    document.querySelectorAll(SCROLL_BOXES).forEach((box) => {
      const style = getComputedStyle(box);
      const sideways = style.overflowX !== "visible" && box.scrollWidth > box.clientWidth + 1;
      const down =
        !["visible", "hidden"].includes(style.overflowY) && box.scrollHeight > box.clientHeight + 1;
      const scrolls = sideways || down;
      let cue = box.nextElementSibling;
      if (!(cue && cue.classList.contains(CUE))) cue = null;
      if (scrolls) {
        const direction = sideways ? "sideways" : "down";
        const { kind, label } = describe(box, direction);
        if (box.tabIndex !== 0) box.tabIndex = 0;
        if (box.getAttribute("role") !== "region") box.setAttribute("role", "region");
        if (box.getAttribute("aria-label") !== label) box.setAttribute("aria-label", label);
        box.classList.add("nl-scrolls");
        if (!cue) {
          cue = document.createElement("p");
          cue.className = CUE;
          cue.setAttribute("aria-hidden", "true"); // the box's name says it already
          cue.textContent = `Scroll the ${kind} ${direction} to see all of it ${sideways ? "\u2192" : "\u2193"}`;
          box.after(cue);
        }
      } else if (box.classList.contains("nl-scrolls")) {
        box.classList.remove("nl-scrolls");
        box.removeAttribute("tabindex");
        box.removeAttribute("role");
        box.removeAttribute("aria-label");
        if (cue) cue.remove();
      }
    });
  }

  let pending = 0;
  function update() {
    if (pending) return;
    pending = requestAnimationFrame(() => {
      pending = 0;
      labelModeButtons();
      nameSearchFields();
      nameToggleButtons();
      markScrollBoxes();
    });
  }

  function start() {
    update();
    window.addEventListener("resize", update);
    window.addEventListener("load", update);
    // Font Awesome swaps icons for SVGs, togglebutton adds its buttons, the panel redraws its
    // tables and images load after this runs: repair again whenever the page changes. Not for
    // changes inside an SVG (the panel's arrows and curves, every step): a drawn SVG keeps the size
    // its own tag gives it, so what scrolls stays as it was (and the scan costs a layout).
    new MutationObserver((records) => {
      if (
        records.some(
          (r) =>
            !(r.target instanceof Element) ||
            !(r.target.closest(`.${CUE}`) || r.target.closest("svg")),
        )
      )
        update();
    }).observe(document.body, { subtree: true, childList: true });
    new MutationObserver(update).observe(document.documentElement, {
      subtree: true,
      attributes: true,
      attributeFilter: ["data-mode", "data-toggle-hint"],
    });
    document
      .querySelectorAll("main img")
      .forEach((img) => img.complete || img.addEventListener("load", update));
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
