"""``normlab study DIR --out OUT``: a folder of teaching sessions analysed as the paper's human study (:mod:`normlab.study`)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from .exit_status import EXIT_FAILED, EXIT_USAGE, say, stopped

__all__ = ["study"]


def study(args) -> int:
    """``normlab study DIR --out OUT``: one line on stderr; exit 2 for bad input (nothing written), 1
    for a failure while writing (``--out`` left as it was: :func:`normlab.study.write_study` writes
    it whole) or when no session could be read, 130 after Ctrl-C and 143 after SIGTERM."""
    from ..study import DEFAULT_FIGURE2, StudyConfig, analyse, check_study_folder, collect_sessions, write_study

    def fail(message, code: int = EXIT_USAGE) -> int:
        say(message if str(message) else type(message).__name__, "study")
        return code

    folder, out = Path(args.folder), Path(args.out)
    if not folder.is_dir():
        return fail(f"no folder at {str(folder)!r}")
    try:
        check_study_folder(out)  # a file, or a folder normlab study did not write: refused before any work
    except (ValueError, TypeError, OSError) as e:
        return fail(e)
    figure2 = DEFAULT_FIGURE2 if args.figure2 is None else None if args.figure2 == "none" else Path(args.figure2)
    if args.figure2 not in (None, "none") and not (figure2 / "mean_curves.csv").is_file():
        return fail(f"--figure2 {args.figure2!r} has no mean_curves.csv (write it with normlab reproduce)")
    try:
        cfg = StudyConfig(
            score_rate=args.score_rate,
            setback_threshold=args.setback_threshold,
            method=args.method,
            include_single=args.include_single,
            people=tuple(p.strip() for p in args.people.split(",") if p.strip()),
            evidence_from=args.evidence_from,
            n_nodes=args.n_nodes,
        )
        sessions, skipped = collect_sessions(folder, exclude=out)
        for s in skipped:
            print(f"normlab study: skipped {s.file}: {s.reason}", file=sys.stderr)
        result = analyse(sessions, cfg, figure2, skipped)
    except (ValueError, OSError) as e:
        return fail(e)
    except KeyboardInterrupt:  # Ctrl-C or SIGTERM while reading or analysing: nothing was written
        word, code = stopped()
        return fail(word, code)
    try:
        write_study(result, out, figures=not args.no_figures)
    except KeyboardInterrupt:
        word, code = stopped()
        return fail(f"{word}; {str(out)!r} is left as it was", code)
    except Exception as e:  # a full disk, a permission, an error while drawing: one line, --out as it was
        named = isinstance(e, OSError) and e.strerror and e.filename is None
        reason = e.strerror if named else str(e) or "no message"
        return fail(f"failed ({type(e).__name__}): {reason}; {str(out)!r} is left as it was", EXIT_FAILED)
    if not result.sessions:
        return fail(f"no session file could be read under {str(folder)!r} (reasons in {out / 'study.json'})", 1)
    share = result.share["share"]
    print(json.dumps({"sessions": len(result.sessions), "skipped": len(skipped), "share_both": share, "out": str(out)}))
    return 0
