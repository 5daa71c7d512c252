"""The run of ``ride-opt reproduce`` already in an output folder: what it finished, and whether it can be resumed.

:func:`ride_opt.study.pipeline.reproduce` rewrites ``results.json`` (and report.md) after
every stage; while the run is not finished -- interrupted by SIGINT/SIGTERM, or killed --
the file carries ``"partial": true``, ``stages_done`` (in order), ``stage_interrupted`` and
``interrupted_by`` (None if the run was killed without a word) and ``resume`` (what a
resumed run needs that is not a result: the FSO1/FSO2 configurations of the design stage).
:func:`previous_run` reads it; :meth:`PreviousRun.mismatch` says which flag differs from
a resumed run's, so a run is only ever finished with the parameters it began with.
"""


from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Dict, List, Optional, Sequence

from ride_opt.errors import ParameterError, ProblemFileError
from ride_opt.files import read_input_text

if TYPE_CHECKING:
    from ride_opt.params import TruckParameters

#: the stages of a run in the order they run; the two ``controllers: ...`` parts are stored inside
#: ``results["controllers"]`` under the key given by :data:`PART_KEYS`
STAGE_ORDER = ("modes", "static_loads", "beaming", "ride", "design", "rls", "controllers",
               "controllers: gravel seed ensemble", "controllers: bump-stop sensitivity", "mpc")
PART_KEYS = {"controllers: gravel seed ensemble": "gravel_seed_ensemble",
             "controllers: bump-stop sensitivity": "bump_stop_sensitivity"}
#: the top-level stages (keys of results.json, the ``--stages`` names)
TOP_STAGES = tuple(s for s in STAGE_ORDER if s not in PART_KEYS)
#: largest results.json read back (a full run writes a few MiB)
RESULTS_MAX_BYTES = 256 * 2**20


@dataclass
class PreviousRun:
    """The ``results.json`` of an earlier run in the output folder.

    Attributes
    ----------
    path : str
        The file.
    results : dict
        Its content.
    """

    path: str
    results: dict

    @property
    def partial(self) -> bool:
        """True for a run that did not finish (interrupted or killed)."""
        return bool(self.results.get("partial"))

    @property
    def stages_done(self) -> List[str]:
        """The stages the run finished (recorded as failed ones included), in order."""
        return [s for s in self.results.get("stages_done") or [] if s in STAGE_ORDER]

    def stage_result(self, stage: str) -> object:
        """The result of ``stage`` (for a ``controllers: ...`` part, its entry in the controller stage)."""
        if stage in PART_KEYS:
            return (self.results.get("controllers") or {}).get(PART_KEYS[stage])
        return self.results.get(stage)

    def reusable(self) -> List[str]:
        """The finished stages a resumed run takes over: every one in :attr:`stages_done` that did not fail.

        A stage that failed is run again (its failure may have been the interrupt's doing, or
        fixed since); a part of the controller stage is only taken over with that stage.
        """
        out = []
        for stage in self.stages_done:
            res = self.stage_result(stage)
            if not isinstance(res, dict) or res.get("status") in ("failed", "skipped"):
                continue
            if stage in PART_KEYS and "controllers" not in out:
                continue
            out.append(stage)
        return out

    @property
    def extra_configs(self) -> Dict[str, dict]:
        """The FSO1/FSO2 run configurations the design stage handed to the controller stage."""
        return dict((self.results.get("resume") or {}).get("extra_configs") or {})

    def stages_asked(self) -> List[str]:
        """The top-level stages the run was asked for (the others are ``{"status": "skipped"}``)."""
        return [s for s in TOP_STAGES if self.results.get(s) != {"status": "skipped"}]

    def mismatch(self, quick: bool, stages: Optional[Sequence[str]], truck_file: str,
                 truck: Optional[dict] = None, settings: Optional[dict] = None,
                 version: Optional[str] = None) -> Optional[str]:
        """What differs between this run's parameters and a new run's (None: nothing does).

        Parameters
        ----------
        quick, stages, truck_file
            The new run's ``--quick``, ``--stages`` (None: all) and truck file.
        truck : dict, optional
            The new run's baseline truck (``to_dict``, JSON values): a changed truck file is a difference.
        settings : dict, optional
            The new run's run sizes (``SETTINGS[...]``, JSON values).
        version : str, optional
            The ride_opt version of the new run.
        """
        meta = self.results.get("meta") or {}
        mode = lambda q: "--quick" if q else "full (no --quick)"  # noqa: E731
        if bool(meta.get("quick")) != bool(quick):
            return f"--quick: the run in the folder is {mode(meta.get('quick'))}, this one {mode(quick)}"
        asked = self.stages_asked()
        new = [s for s in TOP_STAGES if stages is None or s in stages]
        if asked != new:
            return f"--stages: the run in the folder ran {','.join(asked)}, this one asks for {','.join(new)}"
        if str(meta.get("truck_file")) != str(truck_file):
            return f"--truck: the run in the folder used {meta.get('truck_file')}, this one {truck_file}"
        old_truck = (meta.get("trucks") or {}).get("baseline")
        if truck is not None and old_truck is not None and old_truck != truck:
            keys = sorted(k for k in set(old_truck) | set(truck) if old_truck.get(k) != truck.get(k))
            return (f"--truck: {truck_file} changed since the run in the folder began "
                    f"({keys[0]}: {old_truck.get(keys[0])!r} then, {truck.get(keys[0])!r} now)")
        if settings is not None and meta.get("settings") is not None and meta["settings"] != settings:
            return "the run sizes (ride_opt.study.pipeline.SETTINGS) changed since the run in the folder began"
        old_version = (meta.get("versions") or {}).get("ride_opt")
        if version is not None and old_version is not None and old_version != version:
            return f"ride_opt version: the run in the folder was made by {old_version}, this is {version}"
        return None


def results_path(out_dir: str) -> str:
    """``out_dir/results.json``."""
    return os.path.join(os.fspath(out_dir), "results.json")


def previous_run(out_dir: str, flag: str = "--out") -> Optional[PreviousRun]:
    """The run of ``ride-opt reproduce`` in ``out_dir`` (None: the folder has no results.json).

    Raises
    ------
    ParameterError
        ``out_dir/results.json`` exists but is not the results of ``ride-opt reproduce`` (a file
        of the user's or another command's: it is not overwritten), or it cannot be read.
    """
    path = results_path(out_dir)
    if not os.path.lexists(path):
        return None
    why = None
    try:
        results = json.loads(read_input_text(path, "results file", RESULTS_MAX_BYTES))
    except ProblemFileError as exc:
        why = str(exc)
    except json.JSONDecodeError as exc:
        why = f"{path} is not JSON ({exc.msg}, line {exc.lineno})"
    else:
        if not (isinstance(results, dict) and isinstance(results.get("meta"), dict)
                and {"quick", "settings"} <= set(results["meta"]) and "modes" in results):
            why = f"{path} is not the results.json of ride-opt reproduce"
    if why is not None:
        raise ParameterError(flag, str(out_dir), f"a new folder or one holding a ride-opt reproduce run "
                                                 f"({why}; it is not overwritten)")
    return PreviousRun(path, results)


def check_out_dir(out_dir: str, resume: bool, quick: bool, stages: Optional[Sequence[str]], truck_file: str,
                  truck: Optional[TruckParameters] = None) -> Optional[PreviousRun]:
    """Check ``out_dir`` before any work; return the run to resume (or the finished run found with ``resume``).

    Without ``resume`` a folder holding an earlier run's results is written over (a new
    run); a ``results.json`` or ``report.md`` there that is not from ``ride-opt reproduce``
    is refused.  With ``resume`` the folder must hold a run's results.json; a partial run's
    parameters must be those given (:meth:`PreviousRun.mismatch`: ``--quick``, ``--stages``,
    the truck file and its content, the run sizes, the ride_opt version).  The caller tells
    a finished run (``not previous.partial``: nothing to resume) from a partial one.

    Parameters
    ----------
    out_dir : str
    resume : bool
    quick, stages, truck_file
        The new run's ``--quick``, ``--stages`` (None: all) and truck file (as recorded in ``meta.truck_file``).
    truck : ride_opt.params.TruckParameters, optional
        The truck loaded from ``truck_file`` (compared with the one the run recorded).

    Raises
    ------
    ParameterError
        ``--out`` (a file of the user's would be overwritten) or ``--resume`` (nothing to resume
        from, or other parameters), with the folder as the value.
    """
    flag = "--resume" if resume else "--out"
    previous = previous_run(out_dir, flag)
    report = os.path.join(os.fspath(out_dir), "report.md")
    if previous is None and os.path.lexists(report):
        raise ParameterError(flag, str(out_dir), f"a new folder or one holding a ride-opt reproduce run ({report} "
                                                 f"has no results.json beside it; it is not overwritten)")
    if not resume:
        return previous
    if previous is None:
        raise ParameterError("--resume", str(out_dir), f"a folder holding the results.json of an interrupted "
                                                       f"ride-opt reproduce run (there is no {results_path(out_dir)})")
    if previous.partial:
        import ride_opt
        from ride_opt.study.pipeline import SETTINGS, _jsonable

        differs = previous.mismatch(quick, stages, truck_file, None if truck is None else _jsonable(truck.to_dict()),
                                    _jsonable(SETTINGS["quick" if quick else "full"]), ride_opt.__version__)
        if differs:
            raise ParameterError("--resume", str(out_dir), f"the flags of the interrupted run ({differs})")
    return previous
