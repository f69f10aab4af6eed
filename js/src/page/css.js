// The panel's and explorables' stylesheet, injected once by index.js (no extra request).
export const CSS = `
.nl-panel, .nl-explorer {
  font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif;
  font-size: 15px;
  line-height: 1.45;
  border: 1px solid #d0d7de;
  border-radius: 8px;
  padding: 12px;
  margin: 12px 0;
  background: #fff;
  color: #1f2328;
  max-width: 100%;
  box-sizing: border-box;
}
.nl-panel:focus { outline: 2px solid #0969da; }
/* a step redraws the panel's views only: laid out and painted apart from the page around it */
.nl-panel { contain: layout paint; }
.nl-row { display: flex; flex-wrap: wrap; align-items: center; gap: 6px 8px; margin: 6px 0; }
.nl-label { min-width: 5.5em; font-weight: 600; }
.nl-ratings { display: contents; } .nl-ratings[hidden], .nl-row[hidden] { display: none; }
.nl-panel select { font: inherit; min-height: 34px; }
.nl-check { display: inline-flex; align-items: center; gap: 4px; white-space: nowrap; }
.nl-swatch {
  display: inline-block;
  width: 12px;
  height: 12px;
  border: 1px solid #999;
  border-radius: 50%;
  margin: 0 1px 0 3px;
  vertical-align: -1px;
}
.nl-panel button {
  font: inherit;
  padding: 4px 10px;
  border: 1px solid #8c959f;
  border-radius: 6px;
  background: #f6f8fa;
  cursor: pointer;
  min-height: 34px;
}
.nl-panel button:hover:not(:disabled) { background: #eaeef2; }
.nl-panel button:disabled { opacity: 0.45; cursor: not-allowed; }
.nl-panel .nl-r-2 { background: #f8d7da; border-color: #c0392b; }
.nl-panel .nl-r-1 { background: #fde8cc; border-color: #d68910; }
.nl-panel .nl-r1 { background: #d6eaf8; border-color: #2e86c1; }
.nl-panel .nl-r2 { background: #d4efdf; border-color: #1e8449; }
.nl-view { display: flex; flex-wrap: wrap; gap: 12px; align-items: flex-start; }
.nl-view svg, .nl-compare svg, .nl-explorer svg { max-width: 100%; height: auto; }
.nl-plots { margin-top: 8px; }
.nl-teach { flex: 1 1 360px; min-width: 0; }
.nl-proposal-line { margin: 8px 0 4px; } .nl-pi { color: #57606a; white-space: nowrap; }
.nl-counters {
  font-family: ui-monospace, SFMono-Regular, Menlo, monospace;
  font-size: 14px;
  margin-top: 6px;
  overflow-wrap: anywhere;
}
.nl-status { margin-top: 6px; min-height: 1.4em; }
.nl-ok { color: #1a7f37; }
.nl-error { color: #b00020; font-weight: 600; }
.nl-teacher-steps { width: 5.5em; font: inherit; }
.nl-compare { margin-top: 10px; } .nl-compare summary { font-weight: 600; cursor: pointer; }
.nl-compare-plots { display: flex; flex-wrap: wrap; gap: 8px; }
.nl-table-wrap { max-width: 100%; overflow-x: auto; }
.nl-compare-table, .nl-moves { border-collapse: collapse; font-size: 14px; margin: 6px 0; }
.nl-compare-table th, .nl-compare-table td, .nl-moves th, .nl-moves td {
  border: 1px solid #d0d7de;
  padding: 2px 6px;
  text-align: right;
}
.nl-compare-table td:first-child, .nl-moves td:first-child, .nl-moves td:last-child {
  text-align: left;
}
.nl-you td { background: #fff8c5; } .nl-note { color: #57606a; font-size: 14px; }
.nl-cell { cursor: pointer; } .nl-cell:focus { outline: none; stroke: #0969da; stroke-width: 3; }
.nl-busy .nl-grid-view { opacity: 0.85; }
@media (max-width: 600px) {
  .nl-panel, .nl-explorer { padding: 8px; font-size: 14px; }
  .nl-label { min-width: auto; }
}
.nl-answer { margin: 10px 0 4px; }
.nl-answer-form { display: flex; flex-wrap: wrap; align-items: center; gap: 6px 8px; }
.nl-answer-input { font: inherit; padding: 4px 6px; min-height: 34px; min-width: 12em; border: 1px solid #8c959f; border-radius: 6px; }
.nl-answer-choices { display: flex; flex-wrap: wrap; gap: 4px 14px; border: 0; margin: 0; padding: 0; }
.nl-answer-choices legend { float: left; margin-right: 8px; }
.nl-answer-choice { display: inline-flex; align-items: center; gap: 4px; min-height: 34px; }
.nl-answer-button {
  font: inherit;
  padding: 4px 12px;
  min-height: 34px;
  border: 1px solid #8c959f;
  border-radius: 6px;
  background: #f6f8fa;
  cursor: pointer;
}
.nl-answer-input:focus, .nl-answer-button:focus, .nl-answer-choice input:focus { outline: 2px solid #0969da; outline-offset: 1px; }
.nl-answer-verdict { margin: 6px 0 0; min-height: 1.4em; }
.nl-answer[data-verdict="correct"] .nl-answer-verdict { color: #1a7f37; }
.nl-answer[data-verdict="wrong"] .nl-answer-verdict, .nl-answer[data-verdict="unreadable"] .nl-answer-verdict { color: #9a3412; }
/* Touch: every target at least 44x44 CSS px (WCAG 2.5.5); a checkbox's or radio's target is its label.
   Last in the sheet, so that it wins over the compact sizes above. */
@media (pointer: coarse), (max-width: 600px) {
  .nl-panel button, .nl-answer-button { min-height: 44px; min-width: 44px; }
  .nl-panel select, .nl-panel input[type="number"], .nl-answer-input { min-height: 44px; }
  .nl-panel input[type="file"] { min-height: 44px; max-width: 100%; }
  .nl-check, .nl-answer-choice { min-height: 44px; min-width: 44px; }
  .nl-panel input[type="range"], .nl-explorer input[type="range"] { height: 44px; min-width: 44px; margin: 0; }
  .nl-compare summary { min-height: 44px; display: flex; align-items: center; }
  /* the status line (the panel's live region) stays in view below the teaching buttons:
     a "not done" message is seen without scrolling */
  .nl-status {
    position: sticky;
    bottom: 0;
    z-index: 1;
    background: #fff;
    padding: 4px 0;
    border-top: 1px solid #d0d7de;
  }
  /* a sticky box sticks inside its nearest scroll container: the theme's output box around the
     panel (div.cell_output .output: overflow-x auto) would be that, and it never scrolls up or
     down; clip it instead (the panel fits the column), which makes no scroll container */
  div.cell_output div.output:has(> .nl-panel) { overflow-x: clip; overflow-y: visible; }
}
`;
