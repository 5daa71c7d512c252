"""Previews a truck can have for the seat MPC (instead of the recorded oracle preview of thesis §5.9).

Modules: :mod:`~ride_opt.control.preview.model` (linear 15-d.o.f. predictor and sensor model),
:mod:`~ride_opt.control.preview.kalman` (steady-state Kalman filter),
:mod:`~ride_opt.control.preview.road` (look-ahead sensor spec, road knowledge buffer),
:mod:`~ride_opt.control.preview.sensors` (the sensor mounted on the moving truck: its errors and pipeline),
:mod:`~ride_opt.control.preview.sources` (the sources and :class:`PreviewMPCController`),
:mod:`~ride_opt.bench.preview_suite` (full-truck runs, MPC problem files),
:mod:`~ride_opt.sweep.preview_study` (the sources x L x sigma x roads x seeds study).
"""

from ride_opt.control.preview.road import RoadSensorSpec
from ride_opt.control.preview.sensors import SensorErrors, sensor_error_case
from ride_opt.control.preview.sources import PREVIEW_SOURCES, PreviewMPCController, PreviewSpec

__all__ = ["PREVIEW_SOURCES", "PreviewMPCController", "PreviewSpec", "RoadSensorSpec", "SensorErrors",
           "sensor_error_case"]
