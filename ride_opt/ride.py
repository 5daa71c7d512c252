"""Library entry point of ``ride-opt ride``: one ride evaluation with a JSON-ready summary (Table 4.2)."""

import inspect

from ride_opt import thesis_data
from ride_opt import validation as val
from ride_opt.control import make_controller
from ride_opt.control.base import DamperLimits
from ride_opt.frequency import mph, ride_frequency_domain
from ride_opt.models.seat import SeatParameters
from ride_opt.simulate import simulate


def seat_of(truck):
    """The seat parameters of a truck (m_s, k_s, c_s; limits 0.1 and 2 x c_s, eq. 5.18)."""
    return SeatParameters(mass_kg=truck.m_s, k_N_per_m=truck.k_s, c_passive=truck.c_s,
                          c_min=0.1 * truck.c_s, c_max=2.0 * truck.c_s)


def controller_for(name, truck, dt=0.01, **overrides):
    """Create controller ``name`` for the seat of ``truck`` (passes seat/limits where the class takes them)."""
    if name in (None, "passive") and not overrides:
        return None
    from ride_opt.control import CONTROLLERS, _load

    seat = seat_of(truck)
    limits = DamperLimits(c_min=seat.c_min, c_max=seat.c_max, c_passive=seat.c_passive)
    kwargs = {"dt": dt, "limits": limits}
    cls = _load(name) if name in CONTROLLERS else None
    if cls is not None:
        sig = inspect.signature(cls.__init__).parameters
        if "seat" in sig:
            kwargs["seat"] = seat
        if "mass_kg" in sig:
            kwargs["mass_kg"] = seat.mass_kg
        if "k_spring" in sig:
            kwargs["k_spring"] = seat.k_N_per_m
        kwargs = {k: v for k, v in kwargs.items() if k in sig or any(p.kind == p.VAR_KEYWORD for p in sig.values())}
    kwargs.update(overrides)
    return make_controller(name, **kwargs)


def run_ride(truck, road="smooth_highway", speed_mph=60.0, method="time", duration_s=120.0, seed=0,
             controller="passive", dt=0.01, plots_dir=None, preview=None, horizon=None):
    """Evaluate the seat ride and return the summary dict of ``ride-opt ride --json``.

    ``preview`` (a :class:`ride_opt.control.preview.sources.PreviewSpec` or a source name)
    feeds an MPC ``controller`` from that preview source instead of the simulator's recorded
    (oracle) preview; ``horizon`` overrides the MPC horizon.

    Keys: ``weighted_rms_g`` (vertical, longitudinal, total), ``max_seat_stroke_m``,
    ``bump_stop_contacts``, ``comfort_class``, ``parameters``, and ``thesis`` (Table 4.2,
    for the two thesis roads).
    """
    val.one_of("method", method, ("frequency", "time"))
    v = mph(val.positive("speed_mph", speed_mph, "mph"))
    if method == "frequency":
        if controller not in (None, "passive"):
            raise val.ParameterError("controller", controller, "'passive' with --method frequency "
                                     "(a semi-active damper is nonlinear: use --method time)")
        fr = ride_frequency_domain(truck, road, v)
        out = {"weighted_rms_g": fr.weighted_rms_g, "max_seat_stroke_m": fr.expected_max_seat_stroke_m(duration_s),
               "bump_stop_contacts": fr.expected_bump_stop_contacts(duration_s),
               "rms_seat_stroke_m": fr.rms_seat_stroke_m, "comfort_class": fr.comfort_class,
               "parameters": dict(fr.parameters, duration_s=duration_s, speed_mph=speed_mph, method="frequency"),
               "wall_s": fr.wall_s}
        spectra = (fr.bands_vertical, fr.bands_longitudinal)
        sim = None
    else:
        ctrl = controller_for(controller, truck, dt=dt, **({"horizon": horizon} if horizon else {}))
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
    if road in thesis_data.TABLE_4_2 and abs(speed_mph - thesis_data.TABLE_4_2[road]["speed_mph"]) < 1e-9:
        out["thesis"] = thesis_data.TABLE_4_2[road]
    if plots_dir:
        from ride_opt import figures

        out["figures"] = figures.ride_figures(plots_dir, spectra, sim, label=f"{road} {speed_mph:g} mph")
    return out
