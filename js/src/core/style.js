// The look of every view: the mirror of normlab.views.style (checked by test/style.test.js against
// the "style" vectors). The paper's feature colours (Fig. 1), line colours that show on white,
// Figure 2's mixture colours, one arrow geometry (in cell units), and the text colour for a fill.

export const STYLE = Object.freeze({
  /** Cell fill of features 0..4: white, blue, orange, yellow, green (Fig. 1). */
  featureColours: Object.freeze(["#ffffff", "#4f8fd6", "#f39c3d", "#f7dc4a", "#5cb85c"]),
  /** Line colour of each feature's weight: darker shades, grey for white. */
  lineColours: Object.freeze(["#7f7f7f", "#2f6fb8", "#d0690a", "#a88a00", "#3d8f3d"]),
  /** Figure 2's mixtures, from pure demonstration to pure evaluation. */
  mixtureColours: Object.freeze([
    "#00474f",
    "#1b9e9e",
    "#4a2a7a",
    "#a03cc0",
    "#d81b60",
    "#e53935",
    "#7f2a1e",
  ]),
  goalColour: "#2e8b57",
  violationColour: "#c0392b",
  goalColourLight: "#7cc196",
  violationColourLight: "#e8877c",
  proposalColour: "#d62728",
  policyColour: "#333333",
  robotColour: "#222222",
  /** One glyph per action (up, right, down, left, stay). */
  actionArrows: Object.freeze(["\u2191", "\u2192", "\u2193", "\u2190", "\u25cf"]),
  /** normlab.views.style.ARROWS, in cell units. */
  arrows: Object.freeze({
    max_length: 0.45,
    shaft_width: 0.035,
    head_width: 0.13,
    head_length: 0.11,
    stay_radius: 0.05,
    stay_growth: 0.12,
    threshold: 0.05,
    proposal_offset: 0.2,
    proposal_length: 0.62,
    proposal_width: 0.076,
  }),
  /** Text size inside the SVG views, in CSS px at their natural size: the page's smallest body text (14 px). */
  fontPx: 14,
});

const G = STYLE.arrows;

/** Length of the arrow of an action of probability p, in cells (ArrowGeometry.length). */
export function arrowLength(p) {
  return G.max_length * p;
}

/** Radius of the STAY dot of probability p, in cells (ArrowGeometry.stay). */
export function arrowStay(p) {
  return G.stay_radius + G.stay_growth * p;
}

/**
 * [head length, head width] of an arrow of ``length`` and shaft ``width`` (cells; ArrowGeometry.head):
 * the head scales with the shaft, and is at most 45% of the arrow long.
 */
export function arrowHead(length, width = null) {
  const scale = width === null ? 1.0 : width / G.shaft_width;
  return [Math.min(G.head_length * scale, 0.45 * length), G.head_width * scale];
}

/** Opacity of a policy arrow of probability p: faint for unlikely moves (policy_opacity). */
export function policyOpacity(p) {
  return 0.35 + 0.65 * Math.min(Math.max(p, 0.0), 1.0);
}

function luminance(hex) {
  const v = parseInt(hex.slice(1), 16);
  const lin = (c) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
  const [r, g, b] = [(v >> 16) & 255, (v >> 8) & 255, v & 255].map((c) => lin(c / 255));
  return 0.2126 * r + 0.7152 * g + 0.0722 * b;
}

const contrast = (a, b) => {
  const [hi, lo] = [luminance(a), luminance(b)].sort((x, y) => y - x);
  return (hi + 0.05) / (lo + 0.05);
};

/** Black or white, whichever contrasts more with the fill (text_colour_on). */
export function textColourOn(fill) {
  return contrast(fill, "#000000") >= contrast(fill, "#ffffff") ? "#000000" : "#ffffff";
}
