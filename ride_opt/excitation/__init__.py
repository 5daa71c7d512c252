"""Road excitation (thesis §3.2, §3.4.2): road PSDs and the road registry (:mod:`~ride_opt.excitation.psd`),
random profiles and axle inputs (:mod:`~ride_opt.excitation.profiles`), the half-sine bump
(:mod:`~ride_opt.excitation.bump`)."""
