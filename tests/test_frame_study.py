"""The coupled model's beaming mode in ``ride-opt frame-study`` (thesis §4.2, eq. 4.1-4.3, app. C)."""

import json

import numpy as np
import pytest

from ride_opt.analysis.modal import modal_analysis
from ride_opt.cli import main
from ride_opt.design.frame import frame_study, model_beaming
from ride_opt.models.truck import DOF_NAMES, TruckModel
from ride_opt.params import load_truck


@pytest.fixture(scope="module")
def truck():
    return load_truck("baseline_rear_cab")


def test_beaming_shares_are_a_partition_and_pick_table_4_1_mode_10(truck):
    # the shares Re(v_q w_q) over all eigenvalues sum to 1 (V V^-1 = I, to round-off); the leader of
    # the nominal truck is the mode matched to Table 4.1 row 10 (tractor frame beaming)
    lam, V = np.linalg.eig(TruckModel(truck).state_space()[0])
    iq = DOF_NAMES.index("q_t")
    assert np.sum(V[iq] * np.linalg.inv(V)[:, iq]).real == pytest.approx(1.0, abs=1e-9)
    mb = model_beaming(truck)
    assert mb.frequency_hz == pytest.approx(modal_analysis(truck).matched()[9].frequency_hz, rel=1e-9)
    assert mb.share > mb.partner_share


def test_beaming_jump_between_12_and_12_5_hz_is_the_engine_veering(truck):
    # the 11.77 -> 14.20 Hz jump of the plates variant: the pick moves over the 12.12 Hz mode, which
    # holds about as much frame bending as the leader (a veering), and that row says so
    study = frame_study(truck, [12.0, 12.5], variants=("plates",), roads=("smooth_highway",))
    lo, hi = study.rows
    assert lo["model_beaming_hz"] == pytest.approx(11.77, abs=0.005)
    assert hi["model_beaming_hz"] == pytest.approx(14.20, abs=0.005)
    assert lo["model_beaming_note"] is None
    b = hi["model_beaming"]
    assert lo["model_beaming_hz"] < b["partner_hz"] < hi["model_beaming_hz"]
    assert b["partner_share"] > 0.5 and b["share"] > 0.5     # each holds most of q_t: no single beaming mode
    assert "z_e" in hi["model_beaming_note"] and f"{b['partner_hz']:.2f} Hz" in hi["model_beaming_note"]
    out = json.loads(json.dumps(study.to_dict()))
    assert out["rows"][1]["model_beaming_note"] == hi["model_beaming_note"]


def test_frame_study_cli_prints_the_veering_line(capsys):
    assert main(["frame-study", "--fmin", "12", "--fmax", "12.5", "--n", "2"]) == 0
    lines = capsys.readouterr().out.splitlines()
    k = next(i for i, ln in enumerate(lines) if ln.startswith("plates") and "12.5 Hz" in ln)
    assert lines[k + 1].strip().startswith("note: beaming veers with z_e")
    assert not lines[k - 1].strip().startswith("note:")


@pytest.mark.parametrize("variant", ["stiffness", "plates"])
def test_frame_variant_without_a_frequency_names_frequency_hz(truck, variant):
    # a stiffness or plates variant needs the frame frequency wanted: one ParameterError naming it
    # (the channels variant takes a channel instead), raised before the modal analysis of f0
    from ride_opt.design.frame import frame_variant
    from ride_opt.errors import ParameterError

    with pytest.raises(ParameterError, match="frequency_hz") as exc:
        frame_variant(truck, variant)
    assert exc.value.field == "frequency_hz"
