# Helpers shared by the rules. Scenes and their outputs come from the config only.


def scene_cfg(scene):
    return config["scenes"][scene]


def has_scene(scene):
    return scene in config["scenes"]


def torn_spheroid_params(*sections):
    """A rule's params: the FOM part of the scene config plus the named sections only, so
    that a setting of one stage (a figure, another method) does not rerun the others."""

    def params(wc=None):
        from rombench.fom.torn_spheroid import fom_config

        cfg = scene_cfg("torn_spheroid")
        return {**fom_config(cfg), **{s: cfg[s] for s in sections}}

    return params


def fmt_h(h):
    """Mesh size as it appears in file names: 1.0 -> '1.0', 1.25 -> '1.25'."""
    return f"{float(h):g}" if float(h) != int(h) else f"{float(h):.1f}"


def all_outputs():
    out = []
    if has_scene("torn_spheroid"):
        base = f"{RESULTS}/torn_spheroid"
        out += [
            f"{base}/fom/snapshots.h5",
            f"{base}/fom/mesh_convergence.csv",
            f"{base}/figures/mesh_convergence.png",
        ]
        methods = set(scene_cfg("torn_spheroid")["methods"])
        if methods & {"grom", "ml", "podml"}:
            out += [f"{base}/metrics.csv", f"{RESULTS}/summary.md"]
        if methods >= {"grom", "ml", "podml"}:
            out.append(f"{base}/figures/fig9_nodal_error.png")
    for scene in ("immersed_wall", "blasting"):
        if has_scene(scene):
            base = f"{RESULTS}/{scene}"
            out += [f"{base}/fom/snapshots.h5", f"{base}/figures/fom_fields.png"]
            if "nirom" in scene_cfg(scene)["methods"]:
                out += [f"{base}/summary_part.md", f"{RESULTS}/summary.md"]
    if config["stability"]["enabled"] and has_scene("immersed_wall"):
        out.append(f"{RESULTS}/stability/table.csv")
    return out


def summary_parts():
    """The scenes' parts of summary.md, in the order of the config."""
    parts = []
    for scene in config["scenes"]:
        methods = set(scene_cfg(scene)["methods"])
        if methods & {"grom", "ml", "podml", "nirom"}:
            parts.append(f"{RESULTS}/{scene}/summary_part.md")
    return parts


rule summary:
    input:
        summary_parts(),
    output:
        f"{RESULTS}/summary.md",
    params:
        study=STUDY,
    run:
        from rombench.io import atomic_write_text

        text = f"# rombench study `{params.study}`: summary\n\n" + "\n".join(
            open(p, encoding="utf-8").read() for p in input)
        atomic_write_text(output[0], text)
