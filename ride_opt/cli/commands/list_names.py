"""``ride-opt list``: the names the other commands accept (trucks, roads, controllers, problems, sweeps)."""

from ride_opt.cli.commands._common import add_json_argument, command_parser, print_json

KINDS = ("trucks", "roads", "controllers", "problems", "sweeps")


def register(subparsers):
    p = command_parser(subparsers, "list", "list the trucks, roads, controllers, problem files and sweeps by name",
                       ["ride-opt list controllers", "ride-opt list problems --json"],
                       description="List the names that --truck, --road, --controller, --problem and the "
                                   "sweep FILE accept (a path to a .toml file is accepted as well).")
    p.add_argument("kind", choices=KINDS, metavar="KIND", help="one of: " + ", ".join(KINDS))
    add_json_argument(p)
    p.set_defaults(func=run)


def _files(kind):
    from ride_opt.params import PROBLEMS_DIR, read_toml

    out = []
    for path in sorted((PROBLEMS_DIR / kind).glob("*.toml")):
        data = read_toml(path)
        desc = data.get("description", "")
        out.append({"name": path.stem, "description": desc if isinstance(desc, str) else "", "path": str(path),
                    "study": data.get("study") if isinstance(data.get("study"), str) else None})
    return out


def entries(kind):
    """``[{"name", "description", ...}]`` for one kind of name."""
    if kind == "roads":
        from ride_opt.excitation.psd import road_names, road_psd

        out = []
        for n in road_names():
            psd = road_psd(n)
            pars = ", ".join(f"{k} = {v:g}" for k, v in psd.parameters.items())
            law = "Wong, thesis Table 3.2" if psd.model == "wong" else "ISO 8608"
            out.append({"name": n, "description": f"{law}: {pars}", "model": psd.model,
                        "parameters": dict(psd.parameters)})
        return out
    if kind == "controllers":
        from ride_opt.control.registry import controller_entry, controller_names

        out = []
        for n in controller_names():
            e = controller_entry(n)
            out.append({"name": n, "description": e.description, "predictive": e.predictive,
                        "options": dict(e.options)})
        return out
    if kind == "problems":
        return ([dict(r, kind="mpc", used_by="mpc-bench --problem") for r in _files("mpc")]
                + [dict(r, kind="design", used_by="optimize-mounts/optimize-damping --duty-cycle"
                        if r.get("study") == "duty_cycle" else "optimize-mounts/optimize-damping --problem")
                   for r in _files("design")])
    if kind == "sweeps":
        return [dict(r, used_by="sweep FILE") for r in _files("sweeps")]
    return [dict(r, used_by="--truck") for r in _files("trucks")]


def road_file_entries():
    """The measured road files of ``problems/roads`` (``--road NAME`` accepts their stems too)."""
    from ride_opt.excitation.road_files import resolve_road, shipped_road_files

    out = []
    for name in shipped_road_files():
        r = resolve_road(name)
        out.append({"name": name, "description": r.describe(), "path": r.path, "iso_class": r.iso.iso_class})
    return out


def run(args):
    rows = entries(args.kind)
    files = road_file_entries() if args.kind == "roads" else []
    if args.json:
        print_json({"kind": args.kind, "names": rows, **({"files": files} if args.kind == "roads" else {})})
        return 0
    rows = rows + files
    width = max([len(r["name"]) for r in rows] + [4])
    for r in rows:
        extra = f"  [{r['kind']}]" if "kind" in r else ("  (MPC, preview)" if r.get("predictive") else "")
        print(f"{r['name']:{width}s}  {r['description']}{extra}".rstrip())
        if r.get("options"):
            print(" " * (width + 2) + "options: " + ", ".join(f"{k}={v}" for k, v in r["options"].items()))
    return 0
