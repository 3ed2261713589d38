# Helpers shared by the rules. Scenes and their outputs come from the config only.


def scene_cfg(scene):
    return config["scenes"][scene]


def has_scene(scene):
    return scene in config["scenes"]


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
    return out
