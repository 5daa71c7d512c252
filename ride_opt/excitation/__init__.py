"""Road excitation (thesis §3.2, §3.4.2): road PSDs and the road registry (:mod:`~ride_opt.excitation.psd`),
random profiles and axle inputs (:mod:`~ride_opt.excitation.profiles`), the half-sine bump
(:mod:`~ride_opt.excitation.bump`), measured road files and the one resolver of road names
(:mod:`~ride_opt.excitation.road_files`, with :mod:`~ride_opt.excitation.road_csv`,
:mod:`~ride_opt.excitation.crg` and the ISO 8608 class of :mod:`~ride_opt.excitation.iso8608`)."""
