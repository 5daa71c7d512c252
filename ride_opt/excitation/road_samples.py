"""The sample road files of ``problems/roads``, written by the project's own ISO/Wong generator.

``python -m ride_opt.excitation.road_samples [DIR]`` (re)writes them (default ``problems/roads``):

* ``sample_gravel.csv`` -- Wong's gravel PSD (thesis Table 3.2), band 0.1-80 Hz at 40 mph, 420 m at
  0.05 m spacing, seed 2026, CSV ``distance_m,elevation_mm`` (4 decimals: 0.1 um);
* ``sample_highway.crg`` -- Wong's smooth-highway PSD, band 0.1-80 Hz at 60 mph, 600 m at 0.1 m
  spacing, seed 2027, ASAM OpenCRG LRFI (one long section on the reference line, 7 decimals of m).

Both cover a 20 s run at their speed (length >= V T + the 12.665 m wheelbase of the shipped trucks)
and satisfy the spacing rule ``dx <= V / 160 Hz`` from 35.8 mph (gravel: 17.9 mph) up.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

from ride_opt.excitation.profiles import RoadProfile, generate_profile
from ride_opt.excitation.road_files import roads_dir, write_road_crg, write_road_csv
from ride_opt.units import mph


@dataclass(frozen=True)
class RoadSample:
    """Recipe of one sample file.

    Attributes
    ----------
    file : str
        File name in ``problems/roads``.
    road : str
        Registered PSD it is generated from.
    speed_mph : float
        Speed that sets the temporal band 0.1-80 Hz (spatial band ``f / V``).
    length_m, dx_m : float
        Length and spacing, m.
    seed : int
        Generator seed.
    """

    file: str
    road: str
    speed_mph: float
    length_m: float
    dx_m: float
    seed: int

    def profile(self) -> RoadProfile:
        """The generated profile the file holds.

        Returns
        -------
        RoadProfile
        """
        return generate_profile(self.road, length_m=self.length_m, speed_m_s=mph(self.speed_mph), dx_m=self.dx_m,
                                seed=self.seed)


SAMPLES = (RoadSample("sample_gravel.csv", "gravel", 40.0, 420.0, 0.05, 2026),
           RoadSample("sample_highway.crg", "smooth_highway", 60.0, 600.0, 0.1, 2027))


def write_samples(directory: str | Path | None = None) -> list[Path]:
    """Write the sample road files.

    Parameters
    ----------
    directory : str or path-like, optional
        Target folder (default ``problems/roads``).

    Returns
    -------
    list of pathlib.Path
    """
    d = Path(directory) if directory is not None else roads_dir()
    d.mkdir(parents=True, exist_ok=True)
    out = []
    for s in SAMPLES:
        p = s.profile()
        note = (f"ride_opt sample road: {s.road} PSD (thesis Table 3.2, Wong), band 0.1-80 Hz at {s.speed_mph:g} mph, "
                f"{s.length_m:g} m at {s.dx_m:g} m, seed {s.seed}\n"
                "written by python -m ride_opt.excitation.road_samples (ride_opt.excitation.profiles.generate_profile)")
        if s.file.endswith(".csv"):
            out.append(write_road_csv(d / s.file, p.x, p.z, elevation_unit="mm", decimals=4, comment=note))
        else:
            out.append(write_road_crg(d / s.file, p.x, p.z, fmt="LRFI", comment=note))
    return out


if __name__ == "__main__":  # pragma: no cover
    for path in write_samples(sys.argv[1] if len(sys.argv) > 1 else None):
        print(path)
