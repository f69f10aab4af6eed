"""Write the synthetic class of book/data/class_study: scripted people of known behaviour, and bad files.

    python tools/generate/make_synthetic_sessions.py     # -> book/data/class_study (make generate-class; a minute)
    python tools/generate/make_synthetic_sessions.py --out DIR --no-browser

Deterministic: the same files, byte for byte, at every run on one machine (another kind of CPU
may differ in the last bits: tools/generate/check_generated.py, make check-generated, compares the
whole class within normlab.base.tolerance.VECTOR_TOLERANCE). The class is 24 sessions of 40 to 60
steps, each with the learner's default settings (those of Figure 2), taught under the paper's
*study protocol* (each person chooses to instruct or to evaluate before seeing the robot's
proposal; only an evaluation shows it), every step recorded as ``source="scripted"`` (analyse it
with ``normlab study ... --people scripted``), and the default ``rating_scale``
(:data:`~normlab.core.feedback.DEFAULT_RATING_SCALE`, 0.2), as a class teaching on the panels would:

- ``study_like/`` 12 :class:`~normlab.teach.scripted.StudyLikePerson` (instruct while starting out and
  after a setback; evaluate more after an appropriate proposal and as the score grows);
- ``no_rule/`` 10 :class:`~normlab.teach.scripted.NoRulePerson` with P(instruct) = 0.5, whatever happens;
- ``single/`` one person who only instructs and one who only evaluates (``NoRulePerson``, P = 1, 0);

on the paper's worlds: 5x10 ("World 1", many start cells, so proposals in new places, and
setbacks, are common), the 6x6 cells, the 6x6 taught on its 3x3 rooms, and the 3x3. Unless
``--no-browser``, one study-like session (``study_like/person-05.json``) is written by the book's
JavaScript twin (``node js/tools/session.mjs run``) from the same clicks, as a reader who taught on
the static page and pressed "Download session" would send it. ``bad/`` holds what a class also
sends: a foreign JSON file, a session edited by hand, a download cut short, and a text file.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
CLASS_DIR = ROOT / "book" / "data" / "class_study"
sys.path.insert(0, str(ROOT))

from normlab.teach.scripted import NoRulePerson, StudyLikePerson  # noqa: E402
from normlab.teach.session import TeachingSession  # noqa: E402

SEED = 2026
#: (world, teach_on) per person, in order.
W, ROOMS, CELLS, SMALL = ("5x10", None), ("6x6", "rooms"), ("6x6", None), ("3x3", None)
STUDY_WORLDS = [W, W, ROOMS, W, SMALL, W, W, ROOMS, W, CELLS, W, W]
NO_RULE_WORLDS = [W, ROOMS, W, SMALL, W, CELLS, W, ROOMS, W, CELLS]
SINGLE = [("instructs-only", 1.0, ROOMS), ("evaluates-only", 0.0, CELLS)]
BROWSER = "study_like/person-05"


def teach(person, world, teach_on, seed: int, rng: np.random.Generator) -> TeachingSession:
    session = TeachingSession(world, teach_on=teach_on, seed=seed, protocol="study")
    person.teach(session, int(rng.integers(40, 61)), rng)
    return session


def browser_copy(session: TeachingSession, node: str) -> str:
    """The file the static page writes for the same clicks (the JavaScript twin's arithmetic)."""
    ops = []
    for r in session.history:
        if r.saw_proposal and r.kind != "evaluation":
            ops.append(["propose"])
        if r.kind == "instruction":
            ops.append(["instruct", r.action, r.source, r.saw_move])
        elif r.kind == "evaluation":
            ops.append(["evaluate", r.rating, r.source, r.saw_move])
        else:
            ops.append(["skip", r.source, r.saw_move])
    settings = {
        "world": session.ground.name,
        "seed": session.seed,
        "teach_on": session._teach_on,
        "protocol": session.protocol,
        "rating_scale": session.rating_scale,
    }
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "script.json"
        script.write_text(json.dumps({"settings": settings, "ops": ops}))
        out = subprocess.run(
            [node, str(ROOT / "js" / "tools" / "session.mjs"), "run", str(script)],
            capture_output=True,
            text=True,
            timeout=300,
            check=True,
        )
    text = json.dumps(json.loads(out.stdout), indent=1) + "\n"
    again = TeachingSession.from_json(text)  # loads within the cross-language tolerance
    same = [(r.kind, r.state, r.proposal.action, r.rating, r.source, r.saw_proposal) for r in again.history]
    if same != [(r.kind, r.state, r.proposal.action, r.rating, r.source, r.saw_proposal) for r in session.history]:
        raise RuntimeError("the JavaScript twin did not replay the same session")
    return text


BAD = ["bad/foreign.json", "bad/tampered.json", "bad/truncated.json", "bad/notes.txt"]


def people() -> list[tuple[str, object, str, str | None]]:
    """(name, person, world, teach_on) of every session, in order: the k-th is taught with seed k."""
    out = []
    for i, (world, on) in enumerate(STUDY_WORLDS, start=1):
        out.append((f"study_like/person-{i:02d}", StudyLikePerson(), world, on))
    for i, (world, on) in enumerate(NO_RULE_WORLDS, start=1):
        out.append((f"no_rule/person-{i:02d}", NoRulePerson(0.5), world, on))
    for i, (label, p, (world, on)) in enumerate(SINGLE, start=1):
        out.append((f"single/{label}-{i:02d}", NoRulePerson(p), world, on))
    return out


def file_names() -> list[str]:
    """Every file of the class, relative to its folder (computing nothing)."""
    return [f"{name}.json" for name, *_ in people()] + BAD


def bad_files() -> dict[str, str]:
    """What a class also sends: file name -> text."""
    edited = teach(StudyLikePerson(), "3x3", None, 999, np.random.default_rng([SEED, 9]))
    d = json.loads(edited.to_json())
    d["steps"][9]["weights"][3] += 0.01  # "improve" the robot's dislike of yellow by hand
    return {
        "bad/foreign.json": json.dumps({"name": "my-notebook-settings", "theme": "dark"}, indent=1) + "\n",
        "bad/tampered.json": json.dumps(d, indent=1) + "\n",
        "bad/truncated.json": edited.to_json()[:600],
        "bad/notes.txt": "Kim's session is still on the lab laptop; I'll send it on Monday.\n",
    }


def sessions(node: str | None, only=None):
    """(file name, session, text) of each session (those in ``only`` if given), in order."""
    for k, (name, person, world, on) in enumerate(people()):
        rel = f"{name}.json"
        if only is not None and rel not in only:
            continue
        session = teach(person, world, on, seed=k, rng=np.random.default_rng([SEED, k]))
        text = browser_copy(session, node) if name == BROWSER and node is not None else session.to_json()
        yield rel, session, text


def class_files(node: str | None, only=None) -> dict[str, str]:
    """The class in memory: file name (relative to the folder) -> text; only the names in ``only`` if given.

    The same text that :func:`main` writes (tools/generate/check_generated.py compares it with the
    committed files). ``node`` None: the browser's session is written from Python too.
    """
    files = {rel: text for rel, _, text in sessions(node, only)}
    if only is None or any(name in only for name in BAD):
        files.update((k, v) for k, v in bad_files().items() if only is None or k in only)
    return files


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(CLASS_DIR))
    parser.add_argument("--no-browser", action="store_true", help="write every session from Python")
    args = parser.parse_args(argv)
    out = Path(args.out)
    if out.exists():
        shutil.rmtree(out)
    node = None if args.no_browser else shutil.which("node")
    if not args.no_browser and node is None:
        print("node not found: writing every session from Python (--no-browser)", file=sys.stderr)
    for rel, session, text in sessions(node):
        path = out / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        print(f"{rel[: -len('.json')]:<28} {session!r}")
    for rel, text in bad_files().items():
        path = out / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
