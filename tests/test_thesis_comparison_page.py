"""docs/thesis_comparison.md is generated (ride_opt.study.report_thesis) and cannot drift from the code."""

import json
from pathlib import Path

import pytest

from ride_opt.study.common import NOT_CHECKED
from ride_opt.study.report_thesis import comparison_page, comparison_rows

DOCS = Path(__file__).resolve().parents[1] / "docs"
PAGE, INPUTS = DOCS / "thesis_comparison.md", DOCS / "thesis_comparison.json"


@pytest.fixture(scope="module")
def inputs() -> object:
    return json.loads(INPUTS.read_text())


def test_committed_page_is_rendered_from_its_inputs(inputs: object) -> None:
    # regenerate with: python -m ride_opt.study.report_thesis RESULTS.json docs/thesis_comparison.md [DIAG.json]
    assert PAGE.read_text() == comparison_page(inputs)


def test_no_tick_wider_than_its_effect(inputs: object) -> None:
    rows = list(comparison_rows(inputs))
    assert len(rows) > 100                                   # every stage of the run is on the page
    for src, q, r, _ in rows:
        if r.get("tolerance_pp") is not None and r.get("thesis") is not None:
            if r["tolerance_pp"] >= abs(r["thesis"]):
                assert r["within_tolerance"] is None and r["check"] == NOT_CHECKED, (src, q, r)
            else:
                assert r["within_tolerance"] in (True, False), (src, q, r)


def test_every_design_miss_has_its_sensitivity_on_the_page(inputs: object) -> None:
    from ride_opt.study.sensitivity import DESIGN_TARGETS

    sweeps = inputs["design"]["thesis_sensitivity"]["sweeps"]
    assert {s["quantity"] for s in sweeps} == set(DESIGN_TARGETS)
    text = PAGE.read_text()
    for where in {t[1] for t in DESIGN_TARGETS.values()}:
        assert where in text


@pytest.mark.slow
def test_committed_sensitivity_numbers_are_the_codes(inputs: object) -> None:
    # the design sensitivity is exact (frequency domain); IPOPT stops at a KKT tolerance of 1e-8, which moves a
    # change % by far less than 1e-3 pp
    from ride_opt.study.sensitivity import design_sensitivity

    now = {(s.parameter, s.quantity): s.ours for s in design_sensitivity().sweeps}
    for s in inputs["design"]["thesis_sensitivity"]["sweeps"]:
        assert now[(s["parameter"], s["quantity"])] == pytest.approx(s["ours"], abs=1e-3), s["verdict"]
