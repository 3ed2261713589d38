"""Study configuration: load, validate against the JSON Schema, fill defaults, hash.

The schema lives in ``src/rombench/config.schema.yaml`` (package data) (one file for Snakemake and
the library). :func:`validate_config` returns a new, complete config: every ``default`` of
the schema filled in, numbers normalised to the schema's types (``75`` -> ``75.0`` where
the schema says ``number``) so that :func:`config_hash` does not depend on how a value was
spelt, and the semantic checks JSON Schema cannot express applied. Any problem raises
:class:`ConfigError` naming the key path, e.g.
``scenes.torn_spheroid.mesh.h_mm: -1.0 is less than or equal to the minimum of 0``.
"""

from __future__ import annotations

import copy
import hashlib
import json
from collections.abc import Iterable, Mapping
from functools import lru_cache
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import yaml
from jsonschema import validators

from rombench.errors import ConfigError

#: The config schema, package data beside this module (one file for the workflow, the CLI
#: and the tests).
SCHEMA_PATH = Path(__file__).resolve().with_name("config.schema.yaml")

#: Methods that need the scene's POD basis, hence ``pod`` in the same ``methods`` list.
METHODS_NEEDING_POD = ("grom", "podml", "nirom")


# --------------------------------------------------------------------------- loading


def load_config(path: str | Path) -> dict:
    """Read a YAML config file into a dict (not yet validated; see :func:`validate_config`)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: config file does not exist")
    try:
        with path.open(encoding="utf-8") as fh:
            data = _safe_load(fh)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML: {exc}") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be a mapping, got {type(data).__name__}")
    return data


def _safe_load(stream):
    """``yaml.safe_load`` with libyaml's parser where PyYAML has it (the same types; 10
    times faster on the schema, which every Snakemake job parses)."""
    return yaml.load(stream, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


@lru_cache(maxsize=4)
def _load_schema(path: Path) -> dict:
    if not path.is_file():
        raise ConfigError(
            f"config schema not found at {path}: it is package data of rombench "
            "(src/rombench/config.schema.yaml); reinstall the package"
        )
    with path.open(encoding="utf-8") as fh:
        return _safe_load(fh)  # a valid JSON Schema: tests/test_config.py checks it


def load_schema(path: str | Path | None = None) -> dict:
    """Return the config JSON Schema (a fresh copy), from ``path`` or :data:`SCHEMA_PATH`."""
    return copy.deepcopy(_load_schema(Path(path) if path is not None else SCHEMA_PATH))


# --------------------------------------------------------------------------- validation


def _extend_with_defaults(validator_class: type) -> type:
    """A validator class whose ``properties`` keyword also fills missing defaults.

    Defaults are deep-copied, so filling one config never mutates the schema, and are
    filled before the sub-validation, so nested defaults (``newton: {}`` -> its members)
    are filled too.
    """
    validate_properties = validator_class.VALIDATORS["properties"]

    def properties_with_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for name, subschema in properties.items():
                if isinstance(subschema, dict) and "default" in subschema:
                    instance.setdefault(name, copy.deepcopy(subschema["default"]))
        yield from validate_properties(validator, properties, instance, schema)

    return validators.extend(validator_class, {"properties": properties_with_defaults})


def _key_path(path: Iterable[Any]) -> str:
    """``['scenes', 'torn_spheroid', 'pressures_kpa', 3]`` -> ``scenes.torn_spheroid.pressures_kpa[3]``."""
    text = ""
    for part in path:
        if isinstance(part, int):
            text += f"[{part}]"
        else:
            text += f".{part}" if text else str(part)
    return text or "<root>"


def _describe(error: jsonschema.ValidationError) -> str:
    """One line for a schema violation: key path, then what is wrong."""
    where = _key_path(error.absolute_path)
    if error.validator == "additionalProperties" and error.validator_value is False:
        known = set(error.schema.get("properties", {}))
        unknown = sorted(k for k in error.instance if k not in known)
        keys = ", ".join(repr(k) for k in unknown)
        allowed = ", ".join(sorted(known)) or "none"
        noun = "key" if len(unknown) == 1 else "keys"
        return f"{where}: unknown {noun} {keys} (allowed: {allowed})"
    if "propertyNames" in error.relative_schema_path:
        return f"{where}: invalid key {error.instance!r}: {error.message}"
    return f"{where}: {error.message}"


def _resolve(schema: dict, root: dict) -> dict:
    """Follow local ``$ref``s (``#/$defs/...``), merging sibling keywords over the target."""
    while isinstance(schema, dict) and "$ref" in schema:
        ref = schema["$ref"]
        if not ref.startswith("#/"):
            raise ConfigError(f"config schema: only local $ref supported, got {ref!r}")
        target: Any = root
        for part in ref[2:].split("/"):
            target = target[part]
        merged = {**target, **{k: v for k, v in schema.items() if k != "$ref"}}
        schema = merged
    return schema


def _normalise_numbers(instance: Any, schema: dict, root: dict) -> Any:
    """Return ``instance`` with ints as floats where the schema says ``number``, and
    integral floats as ints where it says ``integer`` (a validated instance only)."""
    schema = _resolve(schema, root)
    kind = schema.get("type")
    if isinstance(instance, bool):
        return instance
    if kind == "number" and isinstance(instance, int):
        return float(instance)
    if kind == "integer" and isinstance(instance, float):
        return int(instance)
    if isinstance(instance, dict):
        props = schema.get("properties", {})
        extra = schema.get("additionalProperties")
        out = {}
        for key, value in instance.items():
            sub = props.get(key, extra if isinstance(extra, dict) else {})
            out[key] = _normalise_numbers(value, sub, root)
        return out
    if isinstance(instance, list):
        items = schema.get("items", {})
        return [
            _normalise_numbers(v, items if isinstance(items, dict) else {}, root) for v in instance
        ]
    return instance


def _semantic_errors_torn_spheroid(scene: dict, where: str) -> list[str]:
    """Checks on a (schema-valid) torn_spheroid block that JSON Schema cannot express."""
    pressures = scene["pressures_kpa"]
    errors = _static_scene_errors(scene, where, "pressures_kpa")
    sets = scene["parameter_sets"]
    seen: dict[tuple, str] = {}
    for name, angles in sets.items():
        key = tuple(float(a) for a in angles)
        if key in seen:
            errors.append(
                f"{where}.parameter_sets.{name}: same angles {list(angles)} as "
                f"parameter set {seen[key]!r} (duplicate snapshots)"
            )
        seen.setdefault(key, name)
    conv = scene["mesh_convergence"]
    if conv["parameter_set"] not in sets:
        errors.append(
            f"{where}.mesh_convergence.parameter_set: {conv['parameter_set']!r} is not one of "
            f"the parameter sets ({', '.join(sets)})"
        )
    h = [float(x) for x in conv["h_mm"]]
    duplicates = sorted({x for x in h if h.count(x) > 1})
    if duplicates:
        errors.append(
            f"{where}.mesh_convergence.h_mm: mesh sizes must be distinct, "
            f"{', '.join(repr(x) for x in duplicates)} repeated"
        )
    nodal = scene["nodal_error"]
    absent = [p for p in nodal["pressures_kpa"] if float(p) not in {float(q) for q in pressures}]
    if absent:
        errors.append(f"{where}.nodal_error.pressures_kpa: {absent} not in {where}.pressures_kpa")
    if list(nodal["ml_architecture"]) not in [list(a) for a in scene["ml"]["architectures"]]:
        errors.append(
            f"{where}.nodal_error.ml_architecture: {nodal['ml_architecture']} is not "
            f"one of {where}.ml.architectures"
        )
    limit = min(scene["grom"]["max_basis"], scene["ml"]["podml_max_basis"])
    if nodal["basis_size"] > limit:
        errors.append(
            f"{where}.nodal_error.basis_size: {nodal['basis_size']} exceeds "
            f"min(grom.max_basis, ml.podml_max_basis) = {limit}"
        )
    return errors


def _static_scene_errors(scene: dict, where: str, loads_key: str) -> list[str]:
    """What every static scene needs: strictly increasing loads, and the POD basis for
    the methods built on it."""
    errors = []
    loads = scene[loads_key]
    for i in range(1, len(loads)):
        if not loads[i] > loads[i - 1]:
            errors.append(
                f"{where}.{loads_key}[{i}]: {loads_key} must be strictly increasing, "
                f"got {loads[i]} after {loads[i - 1]}"
            )
            break
    for key, section, limit_key in (
        ("grom_basis_sizes", "grom", "max_basis"),
        ("podml_basis_sizes", "ml", "podml_max_basis"),
    ):
        sizes, limit = scene["table2"][key], scene[section][limit_key]
        if sizes is not None and max(sizes) > limit:
            errors.append(
                f"{where}.table2.{key}: {max(sizes)} exceeds {section}.{limit_key} = {limit}"
            )
    conv = scene["ml"]["converged"]
    if conv["decay_epochs"] is not None and conv["decay_epochs"] > conv["epochs"]:
        errors.append(
            f"{where}.ml.converged.decay_epochs: {conv['decay_epochs']} exceeds the cap "
            f"ml.converged.epochs = {conv['epochs']}"
        )
    grom_methods = {"grom", "ml", "podml"}
    partial = set(scene["methods"]) & grom_methods
    if partial and partial != grom_methods:
        errors.append(
            f"{where}.methods: {sorted(partial)} is part of the [GROM] comparison; its report "
            f"and workflow run grom, ml and podml together: list all three, or none"
        )
    missing_pod = [m for m in scene["methods"] if m in METHODS_NEEDING_POD]
    if missing_pod and "pod" not in scene["methods"]:
        verb = "needs" if len(missing_pod) == 1 else "need"
        errors.append(f"{where}.methods: {', '.join(missing_pod)} {verb} the POD basis; add 'pod'")
    return errors


def _semantic_errors_spring_chain(scene: dict, where: str) -> list[str]:
    return _static_scene_errors(scene, where, "loads")


def _fluid_scene_errors(scene: dict, where: str) -> list[str]:
    """What every fluid scene needs: whole output intervals, figure times in range,
    periodic boundaries in pairs, and (when it runs the NIROM) valid cases."""
    errors = []
    t = scene["time"]
    n = t["t_end"] / t["output_interval"]
    if abs(n - round(n)) > 1e-9 * n:
        errors.append(
            f"{where}.time: t_end {t['t_end']} is not a whole number of output "
            f"intervals {t['output_interval']}"
        )
    late = [x for x in scene["figure_times"] if x > t["t_end"]]
    if late:
        errors.append(f"{where}.figure_times: {late} after time.t_end = {t['t_end']}")
    b = scene["boundaries"]
    for lo, hi in (("left", "right"), ("bottom", "top")):
        if (b[lo] == "periodic") != (b[hi] == "periodic"):
            errors.append(f"{where}.boundaries: periodic must be set on both {lo} and {hi}")
    return errors + (_nirom_errors(scene, where) if "nirom" in scene["methods"] else [])


def _nirom_errors(scene: dict, where: str) -> list[str]:
    """NIROM cases name existing runs, fit in the time levels, show times in range."""
    errors = []
    runs = set(scene.get("runs", {"base": None}))
    t = scene["time"]
    n_levels = round(t["t_end"] / t["output_interval"]) // scene["nirom"]["stride"] + 1
    for name, case in scene["nirom"]["cases"].items():
        at = f"{where}.nirom.cases.{name}"
        unknown = [r for r in [*case["train"], case["predict"]] if r not in runs]
        if unknown:
            errors.append(f"{at}: runs {unknown} do not exist (runs: {sorted(runs)})")
        late = [x for x in case.get("figure_times", []) if x > t["t_end"]]
        if late:
            errors.append(f"{at}.figure_times: {late} after time.t_end = {t['t_end']}")
        too_many = [m for m in case["modes"] if m > n_levels * len(case["train"])]
        if too_many:
            errors.append(
                f"{at}.modes: {too_many} exceed the {n_levels} time levels per run "
                f"(time.t_end / output_interval / nirom.stride + 1)"
            )
    if n_levels < 3:
        errors.append(f"{where}.nirom.stride: leaves {n_levels} time levels; at least 3 needed")
    return errors


def _semantic_errors_blasting(scene: dict, where: str) -> list[str]:
    """Block and borehole inside the box; named runs exist."""
    errors = _fluid_scene_errors(scene, where)
    W, H = scene["domain"]["width"], scene["domain"]["height"]
    half, radius = scene["rock"]["half_width"], scene["borehole"]["radius"]
    if not (radius < half and 2 * half < min(W, H)):
        errors.append(
            f"{where}.rock.half_width: the block (half width {half}) must hold the "
            f"borehole (radius {radius}) and fit in the {W} x {H} box"
        )
    for key in ("training_runs", "test_runs"):
        unknown = [r for r in scene[key] if r not in scene["runs"]]
        if unknown:
            errors.append(f"{where}.{key}: {unknown} are not in runs ({sorted(scene['runs'])})")
    if scene["figure_run"] not in scene["runs"]:
        errors.append(
            f"{where}.figure_run: {scene['figure_run']!r} is not in runs ({sorted(scene['runs'])})"
        )
    return errors


def _semantic_errors_immersed_wall(scene: dict, where: str) -> list[str]:
    """Geometry inside the box, whole number of output intervals, figure times in range."""
    errors = _fluid_scene_errors(scene, where)
    W, H = scene["domain"]["width"], scene["domain"]["height"]
    if not scene["initial"]["interface_x"] < W:
        errors.append(
            f"{where}.initial.interface_x: {scene['initial']['interface_x']} is not "
            f"inside the domain (width {W})"
        )
    s = scene["solid"]
    if (
        s["x_centre"] - s["width"] / 2 <= 0
        or s["x_centre"] + s["width"] / 2 >= W
        or s["height"] >= H
    ):
        errors.append(f"{where}.solid: the beam must lie inside the {W} x {H} domain")
    for side, kind in scene["boundaries"].items():
        if kind == "far_field":
            errors.append(
                f"{where}.boundaries.{side}: far_field needs an ambient state, which only "
                "the blasting scene has"
            )
    return errors


#: Scene name -> semantic checks of its block (adding a scene adds one entry here).
SEMANTIC_CHECKS = {
    "torn_spheroid": _semantic_errors_torn_spheroid,
    "immersed_wall": _semantic_errors_immersed_wall,
    "blasting": _semantic_errors_blasting,
    "spring_chain": _semantic_errors_spring_chain,
}


def _not_finite(node: Any, path: str):
    """A line per NaN or infinite number anywhere in ``node``, naming its key path (JSON
    Schema's bounds do not refuse a NaN: every comparison with it is false)."""
    if isinstance(node, Mapping):
        for key, value in node.items():
            yield from _not_finite(value, f"{path}.{key}" if path else str(key))
    elif isinstance(node, (list, tuple)):
        for i, value in enumerate(node):
            yield from _not_finite(value, f"{path}[{i}]")
    elif isinstance(node, float) and not np.isfinite(node):
        yield f"{path or '<root>'}: {node} is not a finite number"


def validate_config(config: Mapping, schema_path: str | Path | None = None) -> dict:
    """Validate a study config and return a complete copy with the defaults filled in.

    Raises :class:`ConfigError` listing every problem found, one per line, each starting
    with its key path. The input is not modified.
    """
    if not isinstance(config, Mapping):
        raise ConfigError(f"<root>: config must be a mapping, got {type(config).__name__}")
    not_finite = list(_not_finite(config, ""))
    if not_finite:
        raise ConfigError("invalid config:\n  " + "\n  ".join(not_finite))
    schema = load_schema(schema_path)
    filled = copy.deepcopy(dict(config))
    validator_class = _extend_with_defaults(validators.validator_for(schema))
    validator = validator_class(schema)
    errors = sorted(validator.iter_errors(filled), key=lambda e: list(map(str, e.absolute_path)))
    if errors:
        lines = list(dict.fromkeys(_describe(e) for e in errors))
        raise ConfigError("invalid config:\n  " + "\n  ".join(lines))
    filled = _normalise_numbers(filled, schema, schema)
    semantic = []
    for name, scene in filled["scenes"].items():
        check = SEMANTIC_CHECKS.get(name)
        if check is not None:
            semantic.extend(check(scene, f"scenes.{name}"))
    if semantic:
        raise ConfigError("invalid config:\n  " + "\n  ".join(semantic))
    return filled


def load_and_validate(path: str | Path) -> dict:
    """:func:`load_config` then :func:`validate_config`, errors prefixed with the file."""
    try:
        return validate_config(load_config(path))
    except ConfigError as exc:
        message = str(exc)
        prefix = f"{path}: "
        raise ConfigError(message if message.startswith(str(path)) else prefix + message) from None


# --------------------------------------------------------------------------- hashing


def _to_jsonable(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"config_hash: {type(obj).__name__} is not JSON-serialisable")


def canonical_json(obj: Any) -> str:
    """Canonical JSON: sorted keys, no whitespace, no NaN/inf (they raise ValueError)."""
    return json.dumps(
        obj,
        sort_keys=True,
        separators=(",", ":"),
        ensure_ascii=True,
        allow_nan=False,
        default=_to_jsonable,
    )


def config_hash(obj: Any) -> str:
    """SHA-256 hex digest of :func:`canonical_json` of ``obj`` (ties outputs to configs)."""
    return hashlib.sha256(canonical_json(obj).encode("utf-8")).hexdigest()
