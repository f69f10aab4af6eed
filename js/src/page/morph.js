// Redraw a view in place: the markup a view wants is parsed off the page (in a detached element)
// and the live nodes are brought to it one by one (an attribute that changed is set, a text that
// changed is rewritten) instead of being thrown away and built anew. A step of the teaching
// panel appends a point to each curve and rewrites its counters and table: with this it changes
// attributes and texts and creates no elements (the page then restyles no new nodes and reports
// no added or removed nodes to the book's MutationObserver, whose answer is a whole-page scan),
// and nodes keep their identity (focus, hover). Where the structure differs (a curve appears),
// the differing nodes are replaced, so the result is always exactly the markup asked for. (The
// grid's arrows are kept by render.js's setGridSvg, which sets their attributes directly.)

const TEXT = 3;
const ELEMENT = 1;

/**
 * A detached element like ``el`` (its namespace and tag) to parse the new markup in: the context
 * matters (a <tr> parses in a <tbody>, not in a <div>; a <line> in an SVG element).
 */
function scratch(el) {
  return el.ownerDocument.createElementNS(el.namespaceURI, el.localName);
}

function morphAttributes(live, want) {
  const wanted = want.attributes;
  for (let i = 0; i < wanted.length; i++) {
    const { name, value } = wanted[i];
    if (live.getAttribute(name) !== value) live.setAttribute(name, value);
  }
  const had = live.attributes;
  for (let i = had.length - 1; i >= 0; i--) {
    const name = had[i].name;
    if (!want.hasAttribute(name)) live.removeAttribute(name);
  }
}

/** Make ``live``'s children those of ``want`` (detached; its nodes may be moved into ``live``). */
export function morphChildren(live, want) {
  let a = live.firstChild,
    b = want.firstChild;
  while (a && b) {
    const nextA = a.nextSibling,
      nextB = b.nextSibling;
    if (a.nodeType !== b.nodeType || a.nodeName !== b.nodeName) {
      live.replaceChild(b, a);
    } else if (a.nodeType === TEXT) {
      if (a.data !== b.data) a.data = b.data;
    } else if (a.nodeType === ELEMENT) {
      morphAttributes(a, b);
      morphChildren(a, b);
    } else {
      live.replaceChild(b, a);
    }
    a = nextA;
    b = nextB;
  }
  while (a) {
    const n = a.nextSibling;
    live.removeChild(a);
    a = n;
  }
  while (b) {
    const n = b.nextSibling;
    live.appendChild(b);
    b = n;
  }
}

const VOID = new Set(["br", "hr", "img", "input", "wbr"]);
const ENTITIES = { amp: "&", lt: "<", gt: ">", quot: '"', "#39": "'" };
const decode = (s) =>
  s.indexOf("&") < 0 ? s : s.replace(/&(amp|lt|gt|quot|#39);/g, (_, e) => ENTITIES[e]);

/**
 * The markup the views write (render.js, the panel's lines) as a light tree: nodes
 * ``{tag, attrs: [[name, value], ...], children}`` and strings (text), without making DOM nodes.
 * Only that plain dialect is read (quoted attributes, the five entities esc() writes, void <br>);
 * anything else (a comment, another entity, an unclosed tag) gives null, and the caller parses
 * with the browser instead.
 */
export function parseMarkup(html) {
  const root = { tag: "", attrs: [], children: [] };
  const stack = [root];
  const tagRe =
    /<(\/?)([a-zA-Z][a-zA-Z0-9-]*)((?:\s+[a-zA-Z_:][a-zA-Z0-9_:.-]*="[^"<]*")*)\s*(\/?)>/y;
  const attrRe = /\s+([a-zA-Z_:][a-zA-Z0-9_:.-]*)="([^"<]*)"/g;
  let i = 0;
  while (i < html.length) {
    const lt = html.indexOf("<", i);
    const end = lt < 0 ? html.length : lt;
    if (end > i) {
      const text = html.slice(i, end);
      if (/&(?!(amp|lt|gt|quot|#39);)/.test(text) || text.includes(">")) return null;
      stack[stack.length - 1].children.push(decode(text));
    }
    if (lt < 0) break;
    tagRe.lastIndex = lt;
    const m = tagRe.exec(html);
    if (!m) return null;
    const [all, close, name, attrText, selfClose] = m;
    const tag = name.toLowerCase();
    if (close) {
      if (attrText || selfClose || stack.length < 2 || stack[stack.length - 1].tag !== tag)
        return null;
      stack.pop();
    } else {
      const attrs = [];
      for (const a of attrText.matchAll(attrRe)) attrs.push([a[1], decode(a[2])]);
      const node = { tag, attrs, children: [] };
      stack[stack.length - 1].children.push(node);
      if (!selfClose && !VOID.has(tag)) stack.push(node);
    }
    i = lt + all.length;
  }
  return stack.length === 1 ? root.children : null;
}

/** Bring element ``live`` to the parsed ``want``; false if a node would have to change its kind. */
function morphTree(live, want) {
  const attrs = want.attrs;
  for (let i = 0; i < attrs.length; i++) {
    const [name, value] = attrs[i];
    if (live.getAttribute(name) !== value) live.setAttribute(name, value);
  }
  if (live.attributes.length !== attrs.length) {
    const keep = new Set(attrs.map((a) => a[0]));
    for (const name of live.getAttributeNames()) if (!keep.has(name)) live.removeAttribute(name);
  }
  return morphList(live, want.children);
}

function morphList(live, wanted) {
  const kids = live.childNodes;
  if (kids.length !== wanted.length) return false;
  for (let i = 0; i < wanted.length; i++) {
    const a = kids[i],
      b = wanted[i];
    if (typeof b === "string") {
      if (a.nodeType !== TEXT) return false;
      if (a.data !== b) a.data = b;
    } else if (a.nodeType !== ELEMENT || a.localName !== b.tag || !morphTree(a, b)) {
      return false;
    }
  }
  return true;
}

/** The same tags in the same places (so morphList changes attributes and text only). */
function sameShape(live, wanted) {
  const kids = live.childNodes;
  if (kids.length !== wanted.length) return false;
  for (let i = 0; i < wanted.length; i++) {
    const a = kids[i],
      b = wanted[i];
    if (typeof b === "string") {
      if (a.nodeType !== TEXT) return false;
    } else if (a.nodeType !== ELEMENT || a.localName !== b.tag || !sameShape(a, b.children)) {
      return false;
    }
  }
  return true;
}

const SVG_NS = "http://www.w3.org/2000/svg";

/**
 * The DOM nodes of a parsed tree, appended to ``parent`` (detached): elements in the namespace
 * the markup would get there (an <svg> and everything in it in SVG's, else ``parent``'s).
 */
function build(parent, nodes) {
  const doc = parent.ownerDocument;
  for (const n of nodes) {
    if (typeof n === "string") {
      parent.appendChild(doc.createTextNode(n));
      continue;
    }
    const ns = n.tag === "svg" ? SVG_NS : parent.namespaceURI;
    const el = doc.createElementNS(ns, n.tag);
    for (const [name, value] of n.attrs) el.setAttribute(name, value);
    build(el, n.children);
    parent.appendChild(el);
  }
}

/** A detached element like ``el`` holding the nodes of ``html`` (``tree``: its parseMarkup). */
function builtLike(el, tree, html) {
  const want = scratch(el);
  // the views' plain markup is built from its tree (no HTML parser in a click's redraw); anything
  // else is parsed by the browser
  if (tree !== null) build(want, tree);
  else want.innerHTML = html;
  return want;
}

/**
 * The nodes of ``html`` as the children of a detached element like ``el`` (what el.innerHTML = html
 * would make there).
 */
export function parsedLike(el, html) {
  return builtLike(el, parseMarkup(html), html);
}

/**
 * Give ``el`` (an HTML or SVG element) the inner markup ``html``, as el.innerHTML = html would,
 * changing only the nodes that differ.
 */
export function setInner(el, html) {
  // the usual step: the same elements as before, other numbers; read without the browser's parser
  const tree = parseMarkup(html);
  if (tree !== null && sameShape(el, tree)) {
    morphList(el, tree);
    return;
  }
  // another shape (the proposal's arrow becomes its circle, a curve appears)
  morphChildren(el, builtLike(el, tree, html));
}

/** Give ``el`` the text ``text`` (as el.textContent = text), rewriting its one text node in place. */
export function setText(el, text) {
  const t = el.firstChild;
  if (t && t.nodeType === TEXT && t === el.lastChild) {
    if (t.data !== text) t.data = text;
  } else {
    el.textContent = text;
  }
}
