"""The ensemble markdown table: rows best first, values and counts taken from the summary, failures shown."""

from ride_opt.sweep.markdown import ensemble_markdown
from ride_opt.sweep.results import summarize

METRICS = ["weighted_rms_vertical_g", "max_seat_stroke_m", "bump_stop_contacts"]


def _row(controller, seed, value, stroke, contacts, status="ok", diagnostics=None):
    return {"controller": controller, "horizon": None, "road": "gravel", "speed_mph": 40.0, "seed": seed,
            "status": status, "wall_s": 2.0, "weighted_rms_vertical_g": value, "max_seat_stroke_m": stroke,
            "bump_stop_contacts": contacts, "diagnostics": diagnostics or {}, "error": None if status == "ok" else "x"}


def test_rows_are_ranked_and_carry_the_summary_numbers():
    rows = [_row("passive", 0, 0.06, 0.07, 0), _row("passive", 1, 0.07, 0.072, 1),
            _row("lqg", 0, 0.04, 0.08, 2), _row("lqg", 1, 0.05, 0.09, 4),
            _row("qp_mpc", 0, 0.042, 0.06, 0, diagnostics={"fallbacks": 3}),
            _row("qp_mpc", 1, float("nan"), 0.06, 0, status="failed")]
    summary = summarize(rows, METRICS, ["road", "speed_mph", "controller", "horizon"]).to_dict()
    lines = ensemble_markdown(summary)
    body = lines[2:]
    assert [ln.split("|")[1].strip() for ln in body] == ["qp_mpc", "lqg", "passive"]
    lqg = body[1].split("|")
    assert lqg[3].strip().startswith("0.0450")           # mean of 0.04 and 0.05
    assert lqg[4].strip() == "-30.8 %"                   # paired: 100 (0.045 - 0.065) / 0.065
    assert lqg[5].strip() == "9.00" and lqg[6].strip() == "3.00"
    assert "1 failed or missing" in body[0] and "fallbacks 3" in body[0]
