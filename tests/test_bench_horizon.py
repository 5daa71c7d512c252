"""Tests of the MPC horizon sweep (problems/mpc/horizon_sweep.toml, ride_opt.bench.horizon)."""

import json

import pytest

from ride_opt.bench.horizon import (
    is_horizon_sweep,
    load_horizon_sweep,
    plot_horizon_sweep,
    run_horizon_sweep,
    summarize_horizons,
)
from ride_opt.bench.mpc_suite import default_problem_paths, format_table
from ride_opt.cli.commands._common import problem_file
from ride_opt.errors import ParameterError, ProblemFileError
from ride_opt.params import PROBLEMS_DIR

SWEEP = PROBLEMS_DIR / "mpc" / "horizon_sweep.toml"


def test_shipped_sweep_covers_the_required_grid():
    s = load_horizon_sweep(SWEEP)
    assert s.horizons == (5, 10, 20, 50, 100)
    assert set(s.roads) == {("gravel", 40.0), ("smooth_highway", 60.0)}
    assert len(s.seeds) >= 3
    assert {"nmpc", "weighted_nmpc", "qp_mpc"} <= set(s.mpc_variants)
    assert {"passive", "skyhook", "lqg"} <= set(s.baselines)


def test_name_resolves_and_default_suite_skips_sweeps():
    assert problem_file("mpc", "horizon_sweep").resolve() == SWEEP.resolve()
    assert problem_file("mpc", str(SWEEP)).resolve() == SWEEP.resolve()
    assert is_horizon_sweep(SWEEP)
    assert SWEEP not in default_problem_paths()
    with pytest.raises(ProblemFileError, match="horizon_swep"):
        problem_file("mpc", "horizon_swep")


@pytest.mark.parametrize("edit, err, match", [
    ("horizons = [0, 10]", ParameterError, "horizons"),
    ('mpc_variants = ["skyhook"]', ParameterError, "mpc_variants"),
    ('mpc_variants = ["nmcp"]', ParameterError, "mpc_variants"),
    ("colour = 3", ProblemFileError, "colour"),
    ("seeds = [1, 1]", ParameterError, "seeds"),
])
def test_bad_sweep_files_name_the_field(tmp_path, edit, err, match):
    key = edit.split("=")[0].strip()
    lines = [ln for ln in SWEEP.read_text().splitlines() if not ln.startswith(key + " ")]
    lines.insert(0, edit)
    p = tmp_path / "bad.toml"
    p.write_text("\n".join(lines))
    with pytest.raises(err, match=match):
        load_horizon_sweep(p)


def test_tiny_sweep_rows_in_results_schema(tmp_path):
    text = SWEEP.read_text()
    for old, new in (("horizons = [5, 10, 20, 50, 100]", "horizons = [5, 20]"), ("seeds = [0, 1, 2]", "seeds = [4]"),
                     ("quick_duration_s = 3.0", "quick_duration_s = 1.5"),
                     ('mpc_variants = ["nmpc", "weighted_nmpc", "qp_mpc", "preview_mpc"]', 'mpc_variants = ["qp_mpc"]'),
                     ('baselines = ["passive", "skyhook", "lqg"]', 'baselines = ["passive", "skyhook"]'),
                     ('preview_source = "truck"', 'preview_source = "synthetic"')):
        assert old in text
        text = text.replace(old, new)
    p = tmp_path / "tiny.toml"
    p.write_text(text)
    res = run_horizon_sweep(load_horizon_sweep(p), quick=True)
    keys = {(r.problem.split("/")[1], r.variant, r.horizon) for r in res.rows}
    assert keys == {(road, v, N) for road in ("gravel_40mph", "smooth_highway_60mph")
                    for v, N in (("passive", 0), ("skyhook", 0), ("qp_mpc", 5), ("qp_mpc", 20))}
    for r in res.rows:
        assert r.duration_s == 1.5
        if r.variant == "passive":
            assert r.change_vs_passive_pct == 0.0
        if r.variant == "qp_mpc":
            assert r.accounting["solves"] == 150 and r.median_solve_ms > 0
    # every row has the mpc-bench JSON fields, strict JSON
    d = res.to_dict()
    json.dumps(d, allow_nan=False)
    assert {"horizon", "variant", "vertical_g", "total_g", "max_stroke_m", "bump_stop_contacts",
            "median_solve_ms", "accounting"} <= set(d["results"][0])
    summary = summarize_horizons(res.rows)
    assert len(summary) == 8 and all(s["seeds"] == 1 for s in summary)
    assert plot_horizon_sweep(summary, tmp_path / "h.png").stat().st_size > 10_000
    assert "safe_law" in format_table(res)
