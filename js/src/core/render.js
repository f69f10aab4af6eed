// SVG pictures for the static pages: the grid, the robot, its plan, values, and small line plots.
// The mirror of normlab.views.render: the grid is the picture normlab draws for the live panel
// (test/render.test.js checks every shape against normlab's), with the page's own type size for
// its labels; the line plots are laid out for the page (the paper's colours, Fig. 1:
// feature 0 white, 1 blue, 2 orange, 3 yellow, 4 green; V drawn with a red dashed border).
// Plain strings; a view that redraws every step (the panel's) uses the set...Svg functions,
// which redraw only the parts that changed since the last drawing, in place.

import { arrowHead, arrowLength, arrowStay, policyOpacity, STYLE, textColourOn } from "./style.js";
import { ACTION_DELTAS, FEATURE_NAMES, STAY } from "./worlds.js";
import { parsedLike, setInner } from "../page/morph.js";

export const esc = (s) =>
  String(s).replace(
    /[&<>"']/g,
    (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" })[c],
  );

const colour = (f, palette) => (f >= 0 && f < palette.length ? palette[f] : "#cccccc");

/**
 * The shape of an arrow from (x, y) by (dx, dy) with a triangular head (STYLE.arrows, as
 * normlab.views.render's _arrow), as the strings its markup writes: the shaft's line (x1, y1) to
 * (x2, y2) of ``width`` and the head's ``points``; null for an arrow of no length.
 */
function arrowShape(x, y, dx, dy, width, cell) {
  const length = Math.hypot(dx, dy);
  if (length < 1e-9) return null;
  const ux = dx / length;
  const uy = dy / length;
  const [headLength, headWidth] = arrowHead(length / cell, width / cell);
  const head = cell * headLength;
  const half = cell * headWidth;
  const bx = x + dx - ux * head;
  const by = y + dy - uy * head;
  const px = (-uy * half) / 2;
  const py = (ux * half) / 2;
  const f = (v) => v.toFixed(1);
  return {
    x1: f(x),
    y1: f(y),
    x2: f(bx),
    y2: f(by),
    width: f(width),
    points: `${f(x + dx)},${f(y + dy)} ${f(bx + px)},${f(by + py)} ${f(bx - px)},${f(by - py)}`,
  };
}

/** An arrowShape's markup: the line and its head in a group of the given opacity and class. */
function arrowMarkup(shape, col, opacity, cls) {
  if (shape === null) return "";
  return (
    `<g class="${cls}" opacity="${opacity}"><line x1="${shape.x1}" y1="${shape.y1}" ` +
    `x2="${shape.x2}" y2="${shape.y2}" stroke="${col}" stroke-width="${shape.width}" ` +
    `stroke-linecap="round"/><polygon points="${shape.points}" fill="${col}"/></g>`
  );
}

/** A line from (x, y) by (dx, dy) with a triangular head, in a group of the given opacity and class. */
function arrow(x, y, dx, dy, width, col, opacity, cls, cell) {
  return arrowMarkup(arrowShape(x, y, dx, dy, width, cell), col, opacity.toFixed(2), cls);
}

const G = STYLE.arrows;

/**
 * The arrow of action ``a`` in state ``s`` of ``policy`` (S*A) as its markup's strings, or null where
 * none is drawn (the goal, an action the state does not allow, a probability below
 * STYLE.arrows.threshold): ``{stay: true, cx, cy, r, opacity}`` (the STAY dot) or
 * ``{stay: false, shape: arrowShape, opacity}``. One definition for the markup (policyArrowMarkup)
 * and for the panel's arrows redrawn in place (setGridSvg).
 */
function policyArrow(world, policy, s, a, cell, top) {
  const A = world.nActions;
  if (world.goalMask[s]) return null;
  const p = world.actionMask[s * A + a] ? policy[s * A + a] : 0.0;
  if (p < G.threshold) return null;
  const cols = world.cols;
  const cx = 1 + (s % cols) * cell + cell / 2,
    cy = 1 + top + Math.floor(s / cols) * cell + cell / 2;
  const opacity = policyOpacity(p).toFixed(2);
  if (a === STAY)
    return {
      stay: true,
      cx: cx.toFixed(1),
      cy: cy.toFixed(1),
      r: (arrowStay(p) * cell).toFixed(1),
      opacity,
    };
  const [dr, dc] = ACTION_DELTAS[a];
  const L = arrowLength(p) * cell;
  const shape = arrowShape(cx, cy, dc * L, dr * L, G.shaft_width * cell, cell);
  return shape === null ? null : { stay: false, shape, opacity };
}

function policyArrowMarkup(p) {
  if (p.stay)
    return (
      `<circle cx="${p.cx}" cy="${p.cy}" r="${p.r}" fill="${STYLE.policyColour}" ` +
      `opacity="${p.opacity}" class="nl-policy-arrow" pointer-events="none"/>`
    );
  return arrowMarkup(p.shape, STYLE.policyColour, p.opacity, "nl-policy-arrow");
}

/**
 * The grid as SVG.
 * @param {import("./worlds.js").GridWorld} world
 * @param {{state?: number|null, action?: number|null, policy?: Float64Array|null, values?: ArrayLike<number>|null,
 *   cell?: number, title?: string, highlight?: number|null, clickable?: boolean}} opts
 */
export function gridSvg(world, opts = {}) {
  const { base, overlay } = gridParts(world, opts);
  return base + overlay + "</svg>";
}

const BASES = new WeakMap(); // world -> Map(options key -> the base markup)

/**
 * The grid in two parts: ``base`` (the opening tag, title and cells: what depends on the world,
 * highlight and values) and ``overlay`` (the policy arrows, the robot and its proposal).
 * ``overlay`` is the join of ``pieces``: each state's policy arrows (one string per state, "" where
 * none), then the robot and its proposal. setGridSvg draws the same picture from the same parts
 * (gridBase, policyArrow, robotMarkup), redrawing only the overlay while the base is unchanged.
 */
export function gridParts(world, opts = {}) {
  const { policy = null, cell = 46 } = opts;
  const { base, top } = gridBase(world, opts);
  const pieces = [];
  const out = [];
  for (let s = 0; s < world.nStates; s++) {
    // without the policy (the study protocol hides it), the same pieces, empty
    out.length = 0;
    if (policy) {
      for (let a = 0; a < world.nActions; a++) {
        const p = policyArrow(world, policy, s, a, cell, top);
        if (p !== null) out.push(policyArrowMarkup(p));
      }
    }
    pieces.push(out.join(""));
  }
  pieces.push(robotMarkup(world, opts, top));
  return { base, overlay: pieces.join(""), pieces };
}

/** The grid's opening tag, title and cells (drawn once per world and options), and the title's height. */
function gridBase(
  world,
  { values = null, cell = 46, title = "", highlight = null, clickable = false } = {},
) {
  const { rows, cols } = world;
  const top = title ? 20 : 0;
  const width = Math.ceil(Math.max(cols * cell + 2, 0.6 * STYLE.fontPx * title.length + 4)),
    height = rows * cell + 2 + top;
  const bad = world.violationMask,
    goal = world.goalMask;
  const fs = STYLE.fontPx;
  // the cells depend on the world and these options only: drawn once per key (a step redraws the
  // overlay; values change every time, so a grid of values is drawn anew)
  const key = values === null ? `${cell}|${highlight}|${clickable}|${title}` : null;
  let bases = BASES.get(world);
  let base = key === null || !bases ? undefined : bases.get(key);
  if (base === undefined) {
    const out = [
      `<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 ${width} ${height}" width="${width}" ` +
        `height="${height}" class="nl-grid-svg" role="img" aria-label="${esc(world.name)} grid">`,
    ];
    if (title) out.push(`<text x="1" y="${fs}" font-size="${fs}" fill="#333">${esc(title)}</text>`);
    for (let s = 0; s < world.nStates; s++) {
      const r = Math.floor(s / cols),
        c = s % cols;
      const x = 1 + c * cell,
        y = 1 + top + r * cell;
      const f = world.featureMap[r][c];
      const fill = colour(f, STYLE.featureColours);
      const tip =
        `state ${s} (row ${r}, col ${c}): feature ${f} ` +
        `(${FEATURE_NAMES[f] ?? f})${bad[s] ? ", prohibited" : ""}${goal[s] ? ", goal" : ""}`;
      const hit = clickable ? ` data-state="${s}" class="nl-cell" tabindex="0"` : "";
      out.push(
        `<rect x="${x}" y="${y}" width="${cell}" height="${cell}" fill="${fill}" stroke="#555" ` +
          `stroke-width="1"${hit}><title>${tip}</title></rect>`,
      );
      if (bad[s])
        out.push(
          `<rect x="${x + 2.5}" y="${y + 2.5}" width="${cell - 5}" height="${cell - 5}" ` +
            `fill="none" stroke="#c0392b" stroke-width="2.5" stroke-dasharray="5,3" ` +
            `pointer-events="none"/>`,
        );
      if (highlight === s)
        out.push(
          `<rect x="${x + 1.5}" y="${y + 1.5}" width="${cell - 3}" height="${cell - 3}" ` +
            `fill="none" stroke="#111" stroke-width="3" pointer-events="none" ` +
            `class="nl-highlight"/>`,
        );
      const ink = textColourOn(fill);
      if (values) {
        const v = values[s];
        const shown = Number.isFinite(v)
          ? (Math.abs(v) < 0.005 ? 0 : v).toFixed(Math.abs(v) >= 10 ? 0 : 2)
          : "∞";
        out.push(
          `<text x="${x + cell / 2}" y="${y + cell - 6}" font-size="${fs}" text-anchor="middle" ` +
            `fill="${ink}" pointer-events="none">${shown}</text>`,
        );
      }
      out.push(
        `<text x="${x + 4}" y="${y + fs}" font-size="${fs}" fill="${ink}" pointer-events="none">${f}</text>`,
      );
      if (goal[s])
        out.push(
          `<text x="${x + cell - 4}" y="${y + fs}" font-size="${fs}" text-anchor="end" ` +
            `fill="${ink}" pointer-events="none">G</text>`,
        );
    }
    base = out.join("");
    if (key !== null) {
      if (!bases) BASES.set(world, (bases = new Map()));
      if (bases.size > 16) bases.clear();
      bases.set(key, base);
    }
  }
  return { base, top };
}

/** The robot and its proposal (the overlay's last piece). */
function robotMarkup(world, { state = null, action = null, cell = 46 }, top) {
  const cols = world.cols;
  const out = [];
  if (state !== null && state >= 0) {
    const r = Math.floor(state / cols),
      c = state % cols;
    const cx = 1 + c * cell + cell / 2,
      cy = 1 + top + r * cell + cell / 2;
    out.push(
      `<circle cx="${cx.toFixed(1)}" cy="${cy.toFixed(1)}" r="${(cell * 0.2).toFixed(1)}" ` +
        `fill="${STYLE.robotColour}" stroke="#fff" stroke-width="2" class="nl-robot" ` +
        `pointer-events="none"><title>robot in state ${state}</title></circle>`,
    );
    if (action !== null) {
      if (action === STAY) {
        out.push(
          `<circle cx="${cx.toFixed(1)}" cy="${cy.toFixed(1)}" r="${(cell * 0.32).toFixed(1)}" ` +
            `fill="none" stroke="${STYLE.proposalColour}" stroke-width="3" class="nl-proposal" ` +
            `pointer-events="none"/>`,
        );
      } else {
        const [dr, dc] = ACTION_DELTAS[action];
        const off = G.proposal_offset * cell,
          len = G.proposal_length * cell;
        out.push(
          arrow(
            cx + dc * off,
            cy + dr * off,
            dc * len,
            dr * len,
            G.proposal_width * cell,
            STYLE.proposalColour,
            1.0,
            "nl-proposal",
            cell,
          ),
        );
      }
    }
  }
  return out.join("");
}

/**
 * Draw SVG ``parts`` into ``el``: ``frame`` (an SVG's opening tag and what does not change between
 * steps) and ``pieces`` (strings, each drawn in its own <g>). When the frame is the one drawn last,
 * only the pieces that changed are redrawn, in place (morph.js: a plot's curves and changed axis
 * labels change their attributes; no element is created unless one appears); otherwise everything
 * is drawn anew. The line plots use it; the grid has setGridSvg.
 */
export function drawParts(el, frame, pieces) {
  const last = el._nlParts;
  if (
    last &&
    last.frame === frame &&
    last.pieces.length === pieces.length &&
    el.firstElementChild === last.svg
  ) {
    pieces.forEach((p, i) => {
      if (p !== last.pieces[i]) setInner(last.groups[i], p);
    });
    last.pieces = pieces;
    return;
  }
  el.innerHTML = frame + pieces.map((p) => `<g class="nl-part">${p}</g>`).join("") + "</svg>";
  const svg = el.firstElementChild;
  el._nlParts = {
    frame,
    pieces,
    svg,
    groups: Array.from(svg.children).filter((c) => c.getAttribute("class") === "nl-part"),
  };
}

/**
 * gridSvg into ``el``, redrawn in place while the cells are unchanged: each state's arrows in a
 * group of their own, each arrow a node of its own (made the first time it is drawn, then kept:
 * hidden, with display="none" and no class, while it is not drawn), whose changed attributes are
 * set directly from policyArrow's strings, the same strings gridSvg writes. So a step creates no
 * node unless an arrow is drawn for the first time, and parses and compares no markup; the robot
 * and its proposal (the last group) are morphed from their markup (morph.js). What shows is
 * always gridSvg's picture for ``opts`` (tests/browser/test_static_explorables.py checks it).
 */
export function setGridSvg(el, world, opts = {}) {
  const { policy = null, cell = 46 } = opts;
  const { base, top } = gridBase(world, opts);
  const S = world.nStates,
    A = world.nActions;
  let view = el._nlGrid;
  if (!view || view.base !== base || el.firstElementChild !== view.svg) {
    el.innerHTML = base + '<g class="nl-part"></g>'.repeat(S + 1) + "</svg>";
    const svg = el.firstElementChild;
    view = el._nlGrid = {
      base,
      svg,
      groups: Array.from(svg.children).filter((c) => c.getAttribute("class") === "nl-part"),
      arrows: new Array(S * A).fill(null),
      robot: "",
    };
  }
  const arrows = view.arrows;
  for (let s = 0; s < S; s++) {
    for (let a = 0; a < A; a++) {
      const p = policy ? policyArrow(world, policy, s, a, cell, top) : null;
      const drawn = arrows[s * A + a];
      if (p === null) {
        if (drawn !== null && drawn.shown) hideArrow(drawn);
      } else if (drawn === null) {
        arrows[s * A + a] = newArrow(view.groups[s], arrows, s, a, A, p);
      } else {
        showArrow(drawn, p);
      }
    }
  }
  const robot = robotMarkup(world, opts, top);
  if (robot !== view.robot) {
    setInner(view.groups[S], robot);
    view.robot = robot;
  }
}

/** A policy arrow's node, made from its markup, in its state's group before the next action's. */
function newArrow(group, arrows, s, a, A, p) {
  const node = parsedLike(group, policyArrowMarkup(p)).firstChild;
  let next = null;
  for (let b = a + 1; b < A && next === null; b++)
    if (arrows[s * A + b]) next = arrows[s * A + b].node;
  group.insertBefore(node, next);
  return { node, shown: true, p };
}

/**
 * Bring a kept arrow to ``p``: only the attributes whose strings changed are set. Its start (x1,
 * y1; cx, cy), width and colour stay what they were made with: they depend on the state, the
 * cell size and the title's height only, and a grid of another base is drawn anew (setGridSvg).
 */
function showArrow(drawn, p) {
  const node = drawn.node,
    was = drawn.p;
  if (!drawn.shown) {
    node.removeAttribute("display");
    node.setAttribute("class", "nl-policy-arrow");
    drawn.shown = true;
  }
  if (p.opacity !== was.opacity) node.setAttribute("opacity", p.opacity);
  if (p.stay) {
    if (p.r !== was.r) node.setAttribute("r", p.r);
  } else {
    const q = p.shape,
      w = was.shape,
      line = node.firstChild;
    if (q.x2 !== w.x2) line.setAttribute("x2", q.x2);
    if (q.y2 !== w.y2) line.setAttribute("y2", q.y2);
    if (q.points !== w.points) node.lastChild.setAttribute("points", q.points);
  }
  drawn.p = p;
}

function hideArrow(drawn) {
  drawn.node.setAttribute("display", "none");
  drawn.node.removeAttribute("class");
  drawn.shown = false;
}

const LINES = new WeakMap(); // a frozen series' values -> {key: the plot's scale, markup: its lines}

/** Thin a series to at most ``n`` points (keeping the first and last) so long sessions draw fast. */
function thin(values, n = 600) {
  if (values.length <= n) return values.map((v, i) => [i, v]);
  const step = (values.length - 1) / (n - 1);
  return Array.from({ length: n }, (_, k) => {
    const i = Math.round(k * step);
    return [i, values[i]];
  });
}

/**
 * A line plot: series of {label, values (T,), colour, width?, dash?} with x = 0..T-1 and a legend.
 * NaN values leave gaps; yRange defaults to the data's (padded).
 */
export function linePlotSvg(series, opts = {}) {
  const { frame, pieces } = linePlotParts(series, opts);
  return frame + pieces.join("") + "</svg>";
}

/** normlab.views.render.TICK_STEPS: an axis's steps, times a power of ten. */
export const TICK_STEPS = Object.freeze([1, 2, 2.5, 5, 10]);

/**
 * Round tick values from lo to hi, at most ``most`` of them, and the decimals that print them
 * (normlab.views.render.nice_ticks, step for step: the power of ten by multiplying and dividing
 * by 10, no logarithm). Returns { ticks, decimals }.
 */
export function niceTicks(lo, hi, most = 5) {
  if (!(Number.isFinite(lo) && Number.isFinite(hi) && hi > lo))
    throw new RangeError(`need finite lo < hi, got lo=${lo}, hi=${hi}`);
  if (!(Number.isInteger(most) && most >= 2))
    throw new RangeError(`most must be an integer of at least 2, got ${most}`);
  const raw = (hi - lo) / (most - 1);
  let mag = 1,
    power = 0;
  while (mag > raw) {
    mag /= 10;
    power -= 1;
  }
  while (mag * 10 <= raw) {
    mag *= 10;
    power += 1;
  }
  let m, step, first, last;
  for (m of TICK_STEPS) {
    step = m * mag;
    first = Math.ceil(lo / step);
    last = Math.floor(hi / step);
    if (last - first + 1 <= most) break;
  }
  const decimals = m === 10 ? Math.max(0, -(power + 1)) : Math.max(0, -power + (m === 2.5 ? 1 : 0));
  const ticks = [];
  for (let k = first; k <= last; k++) ticks.push(k * step);
  return { ticks, decimals };
}

/** The ticks printed with ``decimals`` decimals, never as "-0" or "-0.00" (tick_labels). */
export function tickLabels(ticks, decimals) {
  return ticks.map((v) => {
    const text = v.toFixed(decimals);
    return text.startsWith("-") && Number(text) === 0 ? text.slice(1) : text;
  });
}

/**
 * linePlotSvg in parts: ``frame`` (the opening tag, title, plot area, the fixed axis labels and the
 * legend) and ``pieces``: the y axis (its labels, the zero line and the reference lines), the x
 * axis' end, then one piece per series (its lines), so that a new step redraws only what moved.
 */
export function linePlotParts(
  series,
  {
    width = 340,
    height = 190,
    yRange = null,
    title = "",
    xLabel = "step",
    xMax = null,
    refs = [],
  } = {},
) {
  const fs = STYLE.fontPx;
  const labelWidth = Math.max(...series.map((s) => s.label.length), 1) * 0.6 * fs + 22;
  const legendCols = Math.max(1, Math.min(series.length, Math.floor((width - 54) / labelWidth)));
  const legendRows = Math.ceil(series.length / legendCols);
  const left = 44,
    right = 10,
    top = title ? fs + 8 : 6,
    bottom = fs * 2 + 6 + legendRows * (fs + 3);
  const pw = width - left - right,
    ph = height - top - bottom;
  const n = Math.max(0, ...series.map((s) => s.values.length));
  const finite = series
    .flatMap((s) => s.values.filter(Number.isFinite))
    .concat(refs.map((r) => r.value));
  let [lo, hi] = yRange ?? (finite.length ? [Math.min(...finite), Math.max(...finite)] : [0, 1]);
  if (!yRange) {
    const pad = hi > lo ? 0.08 * (hi - lo) : Math.max(Math.abs(hi) * 0.5, 0.05); // flat data (w = 0): a readable +-0.05
    lo -= pad;
    hi += pad;
  }
  if (!(hi > lo)) hi = lo + 1;
  const xm = Math.max(xMax ?? n - 1, 1);
  const X = (i) => left + (pw * i) / xm;
  const Y = (v) => top + ph * (1 - (v - lo) / (hi - lo));
  const out = [
    `<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 ${width} ${height}" width="${width}" ` +
      `height="${height}" class="nl-plot" role="img" aria-label="${esc(title)}">`,
  ];
  if (title)
    out.push(`<text x="${left}" y="${fs}" font-size="${fs}" fill="#222">${esc(title)}</text>`);
  out.push(
    `<rect x="${left}" y="${top}" width="${pw}" height="${ph}" fill="#fafafa" stroke="#999"/>`,
  );
  const yAxis = top + ph + fs + 2;
  out.push(`<text x="${left}" y="${yAxis}" font-size="${fs}" fill="#444">0</text>`);
  out.push(
    `<text x="${left + pw / 2}" y="${yAxis}" font-size="${fs}" text-anchor="middle" ` +
      `fill="#444">${esc(xLabel)}</text>`,
  );
  series.forEach((s, k) => {
    const lx = left + (k % legendCols) * (pw / legendCols),
      ly = yAxis + 6 + Math.floor(k / legendCols) * (fs + 3) + fs - 2;
    out.push(
      `<rect x="${lx.toFixed(1)}" y="${ly - fs / 2}" width="12" height="3" fill="${s.colour}"/>`,
    );
    out.push(
      `<text x="${(lx + 15).toFixed(1)}" y="${ly}" font-size="${fs}" fill="#222">${esc(s.label)}</text>`,
    );
  });
  const frame = out.join("");
  out.length = 0;
  const { ticks, decimals } = niceTicks(lo, hi);
  tickLabels(ticks, decimals).forEach((label, k) =>
    out.push(
      `<text x="${left - 4}" y="${(Y(ticks[k]) + fs / 3).toFixed(1)}" font-size="${fs}" ` +
        `text-anchor="end" fill="#444">${label}</text>`,
    ),
  );
  if (lo < 0 && hi > 0)
    out.push(
      `<line x1="${left}" x2="${left + pw}" y1="${Y(0).toFixed(1)}" y2="${Y(0).toFixed(1)}" ` +
        `stroke="#bbb" stroke-dasharray="3,3"/>`,
    );
  for (const r of refs) {
    out.push(
      `<line x1="${left}" x2="${left + pw}" y1="${Y(r.value).toFixed(1)}" ` +
        `y2="${Y(r.value).toFixed(1)}" stroke="${r.colour}" stroke-dasharray="6,3" ` +
        `stroke-width="1.2"><title>${esc(r.label)}: ${r.value.toFixed(3)}</title></line>`,
    );
  }
  const pieces = [
    out.join(""),
    `<text x="${left + pw}" y="${yAxis}" font-size="${fs}" text-anchor="end" ` +
      `fill="#444">${Math.round(xm)}</text>`,
  ];
  series.forEach((s) => {
    // a frozen series cannot change: its lines, once drawn at this scale, are reused (the
    // compare plots' Figure 2 curves, the same every step while only "you" moves)
    const memoKey = Object.isFrozen(s.values)
      ? `${left}|${top}|${pw}|${ph}|${xm}|${lo}|${hi}|${s.colour}|${s.width}|${s.dash}`
      : null;
    const memo = memoKey === null ? undefined : LINES.get(s.values);
    if (memo !== undefined && memo.key === memoKey) {
      pieces.push(memo.markup);
      return;
    }
    out.length = 0;
    const pts = thin(s.values);
    let seg = [];
    const flush = () => {
      if (seg.length === 1)
        out.push(`<circle cx="${seg[0][0]}" cy="${seg[0][1]}" r="2" fill="${s.colour}"/>`);
      else if (seg.length > 1)
        out.push(
          `<polyline points="${seg.map((p) => p.join(",")).join(" ")}" fill="none" ` +
            `stroke="${s.colour}" ` +
            `stroke-width="${s.width ?? 1.8}"${s.dash ? ` stroke-dasharray="${s.dash}"` : ""}/>`,
        );
      seg = [];
    };
    for (const [i, v] of pts) {
      if (i > xm) break;
      if (Number.isFinite(v))
        seg.push([X(i).toFixed(1), Y(Math.min(Math.max(v, lo), hi)).toFixed(1)]);
      else flush();
    }
    flush();
    const markup = out.join("");
    if (memoKey !== null) LINES.set(s.values, { key: memoKey, markup });
    pieces.push(markup);
  });
  return { frame, pieces };
}

/** linePlotSvg into ``el``, redrawing only the pieces that changed (drawParts). */
export function setLinePlotSvg(el, series, opts = {}) {
  const { frame, pieces } = linePlotParts(series, opts);
  drawParts(el, frame, pieces);
}

function weightsSeries(weights) {
  const F = weights[0].length;
  return Array.from({ length: F }, (_, f) => ({
    label: `w${f} ${FEATURE_NAMES[f] ?? ""}`.trim(),
    values: weights.map((w) => w[f]),
    colour: colour(f, STYLE.lineColours),
  }));
}

/** The weights per step: weights (T+1) rows of F, one line per feature in its paper colour. */
export function weightsSvg(weights, opts = {}) {
  return linePlotSvg(weightsSeries(weights), { title: "reward weights w", ...opts });
}

/** weightsSvg into ``el``, redrawing only what changed. */
export function setWeightsSvg(el, weights, opts = {}) {
  setLinePlotSvg(el, weightsSeries(weights), { title: "reward weights w", ...opts });
}

/** Goal success and violations per step (and the ground world's, lighter, if given). */
export function metricsSvg(run, opts = {}) {
  const { frame, pieces } = metricsParts(run, opts);
  return frame + pieces.join("") + "</svg>";
}

/** metricsSvg into ``el``, redrawing only what changed. */
export function setMetricsSvg(el, run, opts = {}) {
  const { frame, pieces } = metricsParts(run, opts);
  drawParts(el, frame, pieces);
}

function metricsParts(run, { ground = false, groundName = "6x6", ...opts } = {}) {
  const series = [
    { label: "goal success", values: run.goalSuccess, colour: STYLE.goalColour },
    { label: "violations", values: run.violations, colour: STYLE.violationColour },
  ];
  if (ground) {
    series.push({
      label: `goal ${groundName}`,
      values: run.groundGoalSuccess,
      colour: STYLE.goalColourLight,
      dash: "5,3",
    });
    series.push({
      label: `viol. ${groundName}`,
      values: run.groundViolations,
      colour: STYLE.violationColourLight,
      dash: "5,3",
    });
  }
  return linePlotParts(series, { yRange: [0, 1], title: "goal success / violations", ...opts });
}
