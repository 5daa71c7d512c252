"""Library entry point of ``ride-opt ride``: one ride evaluation with a JSON-ready summary (Table 4.2)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ride_opt import validation as val
from ride_opt.analysis import reference
from ride_opt.analysis.frequency import ride_frequency_domain
from ride_opt.analysis.simulate import simulate
from ride_opt.control.registry import controller_for_truck
from ride_opt.errors import ParameterError
from ride_opt.excitation.road_files import MeasuredRoad, check_road_for_run, road_label
from ride_opt.units import mph

if TYPE_CHECKING:
    from ride_opt.control.preview.sources import PreviewSpec
    from ride_opt.params import TruckParameters


def run_ride(truck: TruckParameters, road: str = "smooth_highway", speed_mph: float = 60.0, method: str = "time",
             duration_s: float = 120.0, seed: int = 0,
             controller: Any = "passive", dt: float = 0.01, plots_dir: str | None = None,
             preview: PreviewSpec | str | None = None,
             horizon: int | None = None, road_field: str = "road", details: bool = False) -> Any:
    """Evaluate the seat ride and return the summary dict of ``ride-opt ride --json``.

    ``preview`` (a :class:`ride_opt.control.preview.sources.PreviewSpec` or a source name)
    feeds an MPC ``controller`` from that preview source instead of the simulator's recorded
    (oracle) preview; ``horizon`` overrides the MPC horizon.

    Keys: ``weighted_rms_g`` (vertical, longitudinal, total), ``max_seat_stroke_m``,
    ``bump_stop_contacts``, ``comfort_class``, ``parameters``, and ``thesis`` (Table 4.2,
    for the two thesis roads); with a measured road file (:mod:`ride_opt.excitation.road_files`)
    also ``road_file``: the file, its length and spacing and its ISO 8608 class estimated from its PSD.
    The road is checked before any work (``road_field`` names it in the errors, e.g. ``"--road"``).

    ``controller`` is a registry name or a controller object (``step``/``reset``); with
    ``details=True`` the return value is ``(summary, spectra, simulation)`` (the 1/3-octave
    spectra and the :class:`~ride_opt.analysis.simulate.SimulationResult`, None in the
    frequency domain) for :func:`ride_opt.api.ride` / :func:`ride_opt.api.simulate`.
    """
    val.one_of("method", method, ("frequency", "time"))
    v = mph(val.positive("speed_mph", speed_mph, "mph"))
    duration_s = val.positive("duration_s", duration_s, "s")
    wheelbase = float(getattr(truck, "params", truck).axle_positions[-1])
    road_obj = check_road_for_run(road, v, duration_s if method == "time" else None, wheelbase, field=road_field)
    by_name = controller is None or isinstance(controller, str)
    if method == "frequency":
        if controller not in (None, "passive"):
            raise ParameterError("controller", controller, "'passive' with --method frequency "
                                     "(a semi-active damper is nonlinear: use --method time)")
        fr = ride_frequency_domain(truck, road_obj, v)
        out: dict[str, Any] = {"weighted_rms_g": fr.weighted_rms_g, "max_seat_stroke_m": fr.expected_max_seat_stroke_m(duration_s),
               # Rice's expected count of the Gaussian linear response: known to about 1e-3 contacts,
               # so smaller values (e.g. 2e-11) are reported as 0
               "bump_stop_contacts": round(max(fr.expected_bump_stop_contacts(duration_s), 0.0), 3),
               "bump_stop_contacts_note": "expected number in duration_s (Rice level crossings of the Gaussian "
                                          "linear response), rounded to 0.001",
               "rms_seat_stroke_m": fr.rms_seat_stroke_m, "comfort_class": fr.comfort_class,
               "parameters": dict(fr.parameters, duration_s=duration_s, speed_mph=speed_mph, method="frequency"),
               "wall_s": fr.wall_s}
        spectra = (fr.bands_vertical, fr.bands_longitudinal)
        sim = None
    else:
        ctrl = controller_for_truck(controller, truck, dt=dt, **({"horizon": horizon} if horizon else {})) \
            if by_name else controller
        if preview is not None:
            from ride_opt.control.preview.sources import PreviewMPCController, PreviewSpec
            if ctrl is None or not hasattr(ctrl, "horizon"):
                raise ParameterError("preview", getattr(preview, "source", preview),
                                         "only with an MPC controller (nmpc, weighted_nmpc, qp_mpc)")
            ctrl = PreviewMPCController(ctrl, preview if isinstance(preview, PreviewSpec) else PreviewSpec(preview))
        sim = simulate(truck, road_obj if isinstance(road_obj, MeasuredRoad) else road, v, duration_s, seed=seed,
                       controller=ctrl, dt=dt)
        m = sim.metrics
        out = {"weighted_rms_g": m["weighted_rms_g"], "max_seat_stroke_m": m["max_seat_stroke_m"],
               "bump_stop_contacts": m["bump_stop_contacts"], "comfort_class": m["comfort_class"],
               "rms_seat_stroke_m": m["rms_seat_stroke_m"], "vdv_vertical_m_s1_75": m["vdv_vertical_m_s1_75"],
               "weighted_rms_bands_g": m["weighted_rms_bands_g"],
               "parameters": dict(sim.parameters, method="time"), "controller": sim.controller,
               "wall_s": sim.wall_s}
        spectra = m["third_octave"]
    if isinstance(road_obj, MeasuredRoad):
        out["road_file"] = road_obj.to_dict()
    if isinstance(road, str) and road in reference.TABLE_4_2 and abs(speed_mph - reference.TABLE_4_2[road]["speed_mph"]) < 1e-9:
        out["thesis"] = reference.TABLE_4_2[road]
    if plots_dir:
        from ride_opt.plotting import figures

        out["figures"] = figures.ride_figures(plots_dir, spectra, sim, road=road_label(road), speed_mph=speed_mph,
                                              controller=(controller or "passive") if by_name
                                              else out["controller"].get("name", "controller"),
                                              seed=seed if method == "time" else None, method=method)
    return (out, spectra, sim) if details else out
