// Redraw a view in place: the markup a view wants is parsed off the page (in a detached element)
// and the live nodes are brought to it one by one (an attribute that changed is set, a text that
// changed is rewritten) instead of being thrown away and built anew. A step of the teaching
// panel moves its arrows and appends a point to each curve: with this it changes a few hundred
// attributes, creates no elements (the page then restyles no new nodes and reports no added or
// removed nodes to the book's MutationObserver, whose answer is a whole-page scan), and nodes
// keep their identity (focus, hover). Where the structure differs (an arrow appears), the
// differing nodes are replaced, so the result is always exactly the markup asked for.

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

/**
 * Give ``el`` (an HTML or SVG element) the inner markup ``html``, as el.innerHTML = html would,
 * changing only the nodes that differ.
 */
export function setInner(el, html) {
  const want = scratch(el);
  want.innerHTML = html;
  morphChildren(el, want);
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
