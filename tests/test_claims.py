import copy
import json
from pathlib import Path

import pytest

from normlab.run.claims import CLAIMS, TIE, check_claims

SHIPPED = json.loads((Path(__file__).resolve().parents[1] / "results" / "fig2" / "summary.json").read_text())[
    "conditions"
]


def verdicts(summary):
    return [c.verdict for c in check_claims(summary)]


def test_the_shipped_run_verdicts_are_those_of_results_readme():
    checks = check_claims(SHIPPED)
    assert [c.number for c in checks] == [1, 2, 3, 4, 5]
    assert verdicts(SHIPPED) == ["holds", "holds in part", "holds in part", "holds", "holds in part"]
    assert all(c.claim == CLAIMS[c.number] and c.evidence for c in checks)
    assert "6x6: pure demonstration goes from 0.386 down to 0.042, then ends at 0.185" in checks[2].evidence[0]


def test_criteria_respond_to_the_numbers():
    s = copy.deepcopy(SHIPPED)
    # claim 5: make a mixture the fastest to 0.9 on the rooms -> it holds
    s["3x3/0.5"]["first_step_goal_success_0.9"] = 10
    assert verdicts(s)[4] == "holds"
    # ... and make every mixture's violations clearly higher -> only in part again
    for p in ("0.1", "0.3", "0.5", "0.7", "0.9"):
        s["3x3/" + p]["final_violations"] = 0.111 + 2 * TIE
    assert verdicts(s)[4] == "holds in part"
    # claim 1 fails where pure evaluation stops short of the goal in one world
    t = copy.deepcopy(SHIPPED)
    t["6x6/0"]["final_goal_success"] = 0.5
    assert verdicts(t)[0] == "holds in part"
    # claim 3 holds fully once the 6x6 pure-demonstration curve rises to 0.9
    u = copy.deepcopy(SHIPPED)
    u["6x6/1"]["final_goal_success"] = 0.95
    assert verdicts(u)[2] == "holds"
    # claim 4: equal goal success in both worlds -> does not hold
    v = copy.deepcopy(SHIPPED)
    for key in v:
        v[key]["final_goal_success"] = 0.8
    assert verdicts(v)[3] == "does not hold"


def test_bad_summaries_are_named():
    with pytest.raises(ValueError, match="non-empty"):
        check_claims({})
    with pytest.raises(ValueError, match="lacks the mixtures of '6x6'"):
        check_claims({k: v for k, v in SHIPPED.items() if not k.startswith("6x6/")})
