"""ISO 2631-1 ride metrics: Wk/Wd weighting, 1/3-octave RMS, weighted/total RMS, VDV,
MTVV, comfort class, and the ISO 2631:1974 fatigue-decreased-proficiency boundaries.

Thesis §3.3 (eq. 3.15-3.18, Table 3.4, Fig. 3.3), eq. 2.1 (VDV) and §5.4 (ISO 8041
weighting filter); ISO 2631-1:1997 Annex A and §6; ISO 8041-1:2017 Annex B.

Modules, in dependency order:

* :mod:`~ride_opt.comfort.weighting` -- the Wk/Wd analog filters and their digital form;
* :mod:`~ride_opt.comfort.bands` -- 1/3-octave band RMS from a PSD or a signal;
* :mod:`~ride_opt.comfort.classes` -- comfort class of a total weighted RMS (Table 3.4);
* :mod:`~ride_opt.comfort.metrics` -- weighted/total RMS, VDV, MTVV, crest factor, :func:`ride_metrics`;
* :mod:`~ride_opt.comfort.iso1974` -- the ISO 2631:1974 boundaries of Fig. 3.3.

The public functions are importable from :mod:`ride_opt.comfort` itself.
"""

from ride_opt.comfort.bands import (
                                    BandSpectrum,
                                    ThirdOctaveBands,
                                    band_rms_from_psd,
                                    band_rms_from_signal,
                                    nominal_frequency,
                                    third_octave_bands,
                                    weighted_rms_from_bands,
)
from ride_opt.comfort.classes import COMFORT_LEVELS, COMFORT_THRESHOLDS, ComfortClass, comfort_class
from ride_opt.comfort.iso1974 import ISO1974_CRITERIA, ISO1974_FDP_LEVELS, iso2631_1974_boundary, iso2631_1974_shape
from ride_opt.comfort.metrics import (
                                    RideMetrics,
                                    crest_factor,
                                    mtvv,
                                    ride_metrics,
                                    running_rms,
                                    total_weighted_rms,
                                    vdv,
                                    weighted_rms,
)
from ride_opt.comfort.weighting import (
                                    WEIGHTING_NAMES,
                                    WEIGHTING_PARAMETERS,
                                    digital_weighting,
                                    digital_weighting_sos,
                                    weight_signal,
                                    weighting_gain,
                                    weighting_state_space,
                                    weighting_tf,
)

__all__ = ["BandSpectrum", "ThirdOctaveBands", "band_rms_from_psd", "band_rms_from_signal", "nominal_frequency",
           "third_octave_bands", "weighted_rms_from_bands", "COMFORT_LEVELS", "COMFORT_THRESHOLDS", "ComfortClass",
           "comfort_class", "ISO1974_CRITERIA", "ISO1974_FDP_LEVELS", "iso2631_1974_boundary",
           "iso2631_1974_shape", "RideMetrics", "crest_factor", "mtvv", "ride_metrics", "running_rms",
           "total_weighted_rms", "vdv", "weighted_rms", "WEIGHTING_NAMES", "WEIGHTING_PARAMETERS",
           "digital_weighting", "digital_weighting_sos", "weight_signal", "weighting_gain", "weighting_state_space",
           "weighting_tf"]
