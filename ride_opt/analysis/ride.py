"""Library entry point of ``ride-opt ride``: one ride evaluation with a JSON-ready summary (Table 4.2)."""

from ride_opt.analysis import reference
from ride_opt import validation as val
from ride_opt.control.registry import controller_for_truck
from ride_opt.analysis.frequency import ride_frequency_domain
from ride_opt.units import mph
from ride_opt.analysis.simulate import simulate


def run_ride(truck, road="smooth_highway", speed_mph=60.0, method="time", duration_s=120.0, seed=0,
             controller="passive", dt=0.01, plots_dir=None, preview=None, horizon=None, details=False):
    """Evaluate the seat ride and return the summary dict of ``ride-opt ride --json``.

    ``preview`` (a :class:`ride_opt.control.preview.sources.PreviewSpec` or a source name)
    feeds an MPC ``controller`` from that preview source instead of the simulator's recorded
    (oracle) preview; ``horizon`` overrides the MPC horizon.

    Keys: ``weighted_rms_g`` (vertical, longitudinal, total), ``max_seat_stroke_m``,
    ``bump_stop_contacts``, ``comfort_class``, ``parameters``, and ``thesis`` (Table 4.2,
    for the two thesis roads).

    ``controller`` is a registry name or a controller object (``step``/``reset``); with
    ``details=True`` the return value is ``(summary, spectra, simulation)`` (the 1/3-octave
    spectra and the :class:`~ride_opt.analysis.simulate.SimulationResult`, None in the
    frequency domain) for :func:`ride_opt.api.ride` / :func:`ride_opt.api.simulate`.
    """
    val.one_of("method", method, ("frequency", "time"))
    v = mph(val.positive("speed_mph", speed_mph, "mph"))
    duration_s = val.positive("duration_s", duration_s, "s")
    by_name = controller is None or isinstance(controller, str)
    if method == "frequency":
        if controller not in (None, "passive"):
            raise val.ParameterError("controller", controller, "'passive' with --method frequency "
                                     "(a semi-active damper is nonlinear: use --method time)")
        fr = ride_frequency_domain(truck, road, v)
        out = {"weighted_rms_g": fr.weighted_rms_g, "max_seat_stroke_m": fr.expected_max_seat_stroke_m(duration_s),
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
            if not hasattr(ctrl, "horizon"):
                raise val.ParameterError("preview", getattr(preview, "source", preview),
                                         "only with an MPC controller (nmpc, weighted_nmpc, qp_mpc)")
            ctrl = PreviewMPCController(ctrl, preview if isinstance(preview, PreviewSpec) else PreviewSpec(preview))
        sim = simulate(truck, road, v, duration_s, seed=seed, controller=ctrl, dt=dt)
        m = sim.metrics
        out = {"weighted_rms_g": m["weighted_rms_g"], "max_seat_stroke_m": m["max_seat_stroke_m"],
               "bump_stop_contacts": m["bump_stop_contacts"], "comfort_class": m["comfort_class"],
               "rms_seat_stroke_m": m["rms_seat_stroke_m"], "vdv_vertical_m_s1_75": m["vdv_vertical_m_s1_75"],
               "weighted_rms_bands_g": m["weighted_rms_bands_g"],
               "parameters": dict(sim.parameters, method="time"), "controller": sim.controller,
               "wall_s": sim.wall_s}
        spectra = m["third_octave"]
    if road in reference.TABLE_4_2 and abs(speed_mph - reference.TABLE_4_2[road]["speed_mph"]) < 1e-9:
        out["thesis"] = reference.TABLE_4_2[road]
    if plots_dir:
        from ride_opt.plotting import figures

        out["figures"] = figures.ride_figures(plots_dir, spectra, sim, road=road, speed_mph=speed_mph,
                                              controller=(controller or "passive") if by_name
                                              else out["controller"].get("name", "controller"),
                                              seed=seed if method == "time" else None, method=method)
    return (out, spectra, sim) if details else out
