"""Counters of every MPC variant's fallback rule survive into the tables that summarise runs."""

from ride_opt.control.diagnostics import combine, problem_text


def test_soft_and_safe_law_steps_are_summed_and_named():
    runs = [{"soft_steps": 3, "safe_law": 1, "elastic": 5, "statuses": {"solved": 10}, "solve_p99_s": 0.001},
            {"soft_steps": 2, "safe_law": 0, "elastic": 1, "statuses": {"solved": 9, "maximum iterations": 1}}]
    total = combine(runs)
    assert total["soft_steps"] == 5 and total["safe_law"] == 1 and total["elastic"] == 6
    assert total["statuses"] == {"solved": 19, "maximum iterations": 1}
    assert "solve_p99_s" not in total                      # timing figures are not summed
    text = problem_text(total)
    assert "soft_steps 5" in text and "safe_law 1" in text and "elastic" not in text  # elastic = a hard solution
