// The look of every view: the paper's feature colours (Fig. 1), line colours, arrows, fonts.
// Mirrors normlab's palette (checked by test/style.test.js against the "style" vectors).

export const STYLE = Object.freeze({
  /** Cell fill of features 0..4: white, blue, orange, yellow, green (Fig. 1). */
  featureColours: Object.freeze(["#ffffff", "#4f8fd6", "#f39c3d", "#f7dc4a", "#5cb85c"]),
  /** Line colour of each feature's weight (white drawn grey so that it shows). */
  lineColours: Object.freeze(["#8c8c8c", "#2f6fb8", "#e07b12", "#c9a800", "#3d9a3d"]),
  /** One arrow glyph per action (up, right, down, left, stay). */
  actionArrows: Object.freeze(["\u2191", "\u2192", "\u2193", "\u2190", "\u25cf"]),
  goalColour: "#2e8b57",
  violationColour: "#c0392b",
  goalColourLight: "#7cc196",
  violationColourLight: "#e8877c",
  /** Text size inside the SVG views, in CSS px at their natural size (never scaled below it). */
  fontPx: 13,
});
