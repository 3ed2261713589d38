"""Tests of rombench.config: schema validation, defaults, semantic checks, hashing."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from rombench.config import (
    SCHEMA_PATH,
    ConfigError,
    config_hash,
    load_and_validate,
    load_config,
    validate_config,
)

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = [ROOT / "config" / "config.yaml", ROOT / "config" / "smoke.yaml"]
SCENE = "scenes.torn_spheroid"


def minimal() -> dict:
    """The smallest config: the study name and an empty torn_spheroid block."""
    return {"study": "t", "scenes": {"torn_spheroid": {}}}


def scene(config: dict) -> dict:
    return config["scenes"]["torn_spheroid"]


def raises_at(config: dict, *fragments: str) -> str:
    """Assert validate_config raises ConfigError whose message holds every fragment."""
    with pytest.raises(ConfigError) as info:
        validate_config(config)
    message = str(info.value)
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    return message


def test_schema_file_is_found():
    assert SCHEMA_PATH.is_file()


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_shipped_configs_validate(path):
    config = load_and_validate(path)
    assert config["study"] == {"config": "paper", "smoke": "smoke"}[path.stem]
    ts = scene(config)
    assert ts["methods"] == ["pod", "grom", "ml", "podml"]
    assert ts["pressures_kpa"][-1] == 75.0


def test_paper_size_blasting_config_is_the_papers_size():
    """config/blasting_paper_size.yaml: the schema's defaults, i.e. the paper's mesh sizes."""
    config = load_and_validate(ROOT / "config" / "blasting_paper_size.yaml")
    assert list(config["scenes"]) == ["blasting"] and not config["stability"]["enabled"]
    b = config["scenes"]["blasting"]
    assert (b["grid"]["nx"], b["grid"]["ny"]) == (220, 220)  # 48400 cells (paper: 48600 nodes)
    assert 2 * b["rock"]["n_around"] * b["rock"]["n_radial"] == 16200  # the paper's triangles


def test_paper_config_is_the_paper_study():
    ts = scene(load_and_validate(CONFIGS[0]))
    assert len(ts["parameter_sets"]) == 8
    assert ts["parameter_sets"]["mu6"] == [35.0, 25.0, 65.0]
    pressures = ts["pressures_kpa"]
    assert pressures == [2.5 * k for k in range(1, 31)]
    assert ts["mesh"]["h_mm"] == 1.0
    assert ts["mesh_convergence"]["h_mm"] == [2.0, 1.8, 1.6, 1.4, 1.2, 1.0]


def test_paper_config_equals_schema_defaults():
    """config.yaml writes out the defaults: validating an empty scene gives the same block."""
    paper = scene(load_and_validate(CONFIGS[0]))
    defaults = scene(validate_config(minimal()))
    assert paper == defaults


def test_smoke_config_values():
    ts = scene(load_and_validate(CONFIGS[1]))
    assert ts["mesh"]["h_mm"] == 2.0
    assert list(ts["parameter_sets"]) == ["mu1", "mu2", "mu3"]
    assert ts["pressures_kpa"] == [12.5, 25.0, 37.5, 50.0, 62.5, 75.0]
    assert ts["mesh_convergence"] == {
        "parameter_set": "mu1",
        "pressure_kpa": 75.0,
        "h_mm": [2.4, 2.0],
    }


def test_defaults_filled_when_newton_omitted():
    config = load_config(CONFIGS[1])
    scene(config).pop("newton", None)
    filled = validate_config(config)
    assert scene(filled)["newton"] == {
        "rtol": 1e-10,
        "max_iterations": 30,
        "max_bisections": 8,
        "line_search": True,
    }
    assert "newton" not in scene(config), "the input must not be modified"


def test_partial_block_gets_remaining_defaults():
    config = minimal()
    scene(config)["newton"] = {"max_iterations": 50}
    newton = scene(validate_config(config))["newton"]
    assert newton["max_iterations"] == 50
    assert newton["rtol"] == 1e-10


def test_defaults_are_not_shared_between_calls():
    first = validate_config(minimal())
    scene(first)["geometry"]["truncation"] = 0.5
    scene(first)["parameter_sets"]["mu1"][0] = 0.0
    second = validate_config(minimal())
    assert scene(second)["geometry"]["truncation"] == 0.8
    assert scene(second)["parameter_sets"]["mu1"][0] == 35.0


def test_unknown_key_names_path():
    config = minimal()
    scene(config)["mesh_sise"] = {"h_mm": 1.0}
    raises_at(config, f"{SCENE}: unknown key 'mesh_sise'")


def test_unknown_nested_and_top_level_keys():
    config = minimal()
    scene(config)["material"] = {"C10": 0.006}
    config["stduy"] = "x"
    raises_at(config, f"{SCENE}.material: unknown key 'C10'", "<root>: unknown key 'stduy'")


def test_unknown_scene():
    config = minimal()
    config["scenes"]["torn_spheroidd"] = {}
    raises_at(config, "scenes: unknown key 'torn_spheroidd'")


def test_wrong_type_names_path():
    config = minimal()
    scene(config)["mesh"] = {"layers": "two"}
    raises_at(config, f"{SCENE}.mesh.layers: 'two' is not of type 'integer'")


def test_negative_h_mm():
    config = minimal()
    scene(config)["mesh"] = {"h_mm": -1.0}
    raises_at(config, f"{SCENE}.mesh.h_mm: -1.0 is less than or equal to the minimum of 0")


def test_bad_value_inside_list_names_index():
    config = minimal()
    scene(config)["mesh_convergence"] = {"h_mm": [2.0, 0.0]}
    raises_at(config, f"{SCENE}.mesh_convergence.h_mm[1]:")


def test_empty_pressures():
    config = minimal()
    scene(config)["pressures_kpa"] = []
    raises_at(config, f"{SCENE}.pressures_kpa:", "non-empty")


@pytest.mark.parametrize("pressures", [[5.0, 2.5], [2.5, 5.0, 5.0, 7.5]])
def test_non_increasing_pressures(pressures):
    config = minimal()
    scene(config)["pressures_kpa"] = pressures
    raises_at(config, f"{SCENE}.pressures_kpa[", "strictly increasing")


def test_bad_parameter_set_name():
    config = minimal()
    scene(config)["parameter_sets"] = {"mu1": [35, 35, 55], "set2": [25, 25, 65]}
    raises_at(config, f"{SCENE}.parameter_sets: invalid key 'set2'")


def test_mesh_convergence_must_name_existing_parameter_set():
    config = minimal()
    scene(config)["parameter_sets"] = {"mu1": [35, 35, 55]}
    scene(config)["mesh_convergence"] = {"parameter_set": "mu4"}
    raises_at(config, f"{SCENE}.mesh_convergence.parameter_set: 'mu4' is not one of")


def test_nodal_error_must_name_existing_snapshots_and_network():
    config = minimal()
    scene(config)["nodal_error"] = {
        "pressures_kpa": [2.5, 56.0],
        "ml_architecture": [64, 2],
        "basis_size": 101,
    }
    raises_at(
        config,
        f"{SCENE}.nodal_error.pressures_kpa: [56.0] not in",
        f"{SCENE}.nodal_error.ml_architecture: [64, 2] is not one of",
        f"{SCENE}.nodal_error.basis_size: 101 exceeds",
    )


def test_parameter_set_needs_three_angles_in_range():
    config = minimal()
    scene(config)["parameter_sets"] = {"mu1": [35, 35], "mu2": [35, 35, 95]}
    raises_at(config, f"{SCENE}.parameter_sets.mu1:", f"{SCENE}.parameter_sets.mu2[2]:")


def test_duplicate_mesh_sizes():
    config = minimal()
    scene(config)["mesh_convergence"] = {"h_mm": [2.0, 1.0, 2]}
    raises_at(config, f"{SCENE}.mesh_convergence.h_mm: mesh sizes must be distinct")


def test_bounds_on_material_and_geometry():
    config = minimal()
    scene(config)["material"] = {"kappa": 0.4}
    scene(config)["geometry"] = {"truncation": 1.0, "tear_width_mm": 0.0}
    raises_at(config, f"{SCENE}.material.kappa:", f"{SCENE}.geometry.truncation:")
    scene(config)["material"] = {"kappa": 1 / 3}
    scene(config)["geometry"] = {"tear_width_mm": 0.0}
    validate_config(config)  # the bounds themselves are allowed


def test_unknown_method_and_duplicate_method():
    config = minimal()
    scene(config)["methods"] = ["pod", "dmd"]
    raises_at(config, f"{SCENE}.methods[1]:")
    scene(config)["methods"] = ["pod", "pod"]
    raises_at(config, f"{SCENE}.methods:", "non-unique")


def test_bad_study_name_and_missing_study():
    raises_at({"study": "Paper Run", "scenes": {"torn_spheroid": {}}}, "study:")
    raises_at({"scenes": {"torn_spheroid": {}}}, "'study' is a required property")


def test_load_config_errors(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        load_config(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("study: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(bad)
    listy = tmp_path / "list.yaml"
    listy.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="top level must be a mapping"):
        load_config(listy)


def test_missing_schema_is_reported(tmp_path):
    with pytest.raises(ConfigError, match="schema not found"):
        validate_config(minimal(), schema_path=tmp_path / "missing.schema.yaml")


def test_config_hash_is_canonical():
    a = {"b": [1.0, 2.0], "a": {"y": 1, "x": "s"}}
    b = {"a": {"x": "s", "y": 1}, "b": [1.0, 2.0]}
    assert config_hash(a) == config_hash(b)
    assert len(config_hash(a)) == 64
    c = copy.deepcopy(a)
    c["b"][1] = 2.5
    assert config_hash(c) != config_hash(a)


def test_config_hash_independent_of_number_spelling(tmp_path):
    """75 and 75.0 for a 'number' give the same validated config and hash."""
    text = (CONFIGS[1]).read_text().replace("pressure_kpa: 75.0", "pressure_kpa: 75")
    assert "pressure_kpa: 75\n" in text
    path = tmp_path / "smoke.yaml"
    path.write_text(text)
    assert config_hash(load_and_validate(path)) == config_hash(load_and_validate(CONFIGS[1]))


def test_config_hash_refuses_nan():
    with pytest.raises(ValueError):
        config_hash({"x": float("nan")})


def test_schema_is_valid_yaml_with_closed_objects():
    """Every object schema in the file closes itself with additionalProperties."""
    schema = yaml.safe_load(SCHEMA_PATH.read_text())

    def walk(node, where):
        if isinstance(node, dict):
            if node.get("type") == "object":
                assert "additionalProperties" in node, where
            for key, value in node.items():
                walk(value, f"{where}/{key}")
        elif isinstance(node, list):
            for i, value in enumerate(node):
                walk(value, f"{where}/{i}")

    walk(schema, "#")


def test_immersed_wall_semantic_checks():
    config = {
        "study": "t",
        "scenes": {
            "immersed_wall": {
                "initial": {"interface_x": 5.0},
                "solid": {"x_centre": 3.95},
                "time": {"t_end": 0.8, "output_interval": 0.003},
                "figure_times": [0.3, 0.9],
                "boundaries": {"left": "periodic"},
            }
        },
    }
    where = "scenes.immersed_wall"
    raises_at(
        config,
        f"{where}.initial.interface_x: 5.0 is not inside",
        f"{where}.solid: the beam must lie inside",
        f"{where}.time: t_end 0.8 is not a whole",
        f"{where}.figure_times: [0.9] after",
        f"{where}.boundaries: periodic must be set",
    )


def test_immersed_wall_unknown_key_and_bad_value():
    config = {"study": "t", "scenes": {"immersed_wall": {"grid": {"nx": 2}}}}
    raises_at(config, "scenes.immersed_wall.grid.nx")
    config = {"study": "t", "scenes": {"immersed_wall": {"solid": {"fractured": True}}}}
    raises_at(config, "scenes.immersed_wall.solid", "fractured")


@pytest.mark.parametrize("method", ["podrbf", "nirom"])
def test_a_method_without_rules_is_refused_by_name(method):
    """torn_spheroid lists only the methods the workflow has rules for there."""
    config = minimal()
    scene(config)["methods"] = ["pod", "grom", method]
    raises_at(config, f"{SCENE}.methods[2]:", repr(method))


def test_table2_sizes_must_lie_within_the_computed_basis():
    config = minimal()
    scene(config)["grom"] = {"max_basis": 12}
    scene(config)["table2"] = {"grom_basis_sizes": [1, 20]}
    raises_at(config, f"{SCENE}.table2.grom_basis_sizes: 20 exceeds grom.max_basis = 12")
    scene(config)["table2"] = {"podml_basis_sizes": [200]}
    raises_at(config, f"{SCENE}.table2.podml_basis_sizes: 200 exceeds ml.podml_max_basis")


def test_the_grom_methods_run_together():
    """The [GROM] report and its rules need G-ROM, ML and POD-ML: a part of them is refused
    by name rather than silently run in full."""
    config = minimal()
    scene(config)["methods"] = ["pod", "grom"]
    raises_at(config, f"{SCENE}.methods: ['grom'] is part of the [GROM] comparison")
    scene(config)["methods"] = ["pod"]
    validate_config(config)


def test_the_schema_is_a_valid_json_schema():
    """Checked here once, not at every load (each Snakemake job parses the workflow)."""
    import jsonschema

    from rombench.config import load_schema

    schema = load_schema()
    jsonschema.validators.validator_for(schema).check_schema(schema)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_a_non_finite_number_is_refused_at_the_door_naming_its_key(bad, tmp_path):
    """JSON Schema bounds let a NaN through (every comparison with it is false): a NaN
    fibre angle used to reach the FOM and fail its Newton solve without naming either."""
    cfg = minimal()
    cfg["scenes"]["torn_spheroid"]["parameter_sets"] = {"mu1": [35.0, bad, 55.0]}
    with pytest.raises(ConfigError, match=r"scenes\.torn_spheroid\.parameter_sets\.mu1\[1\]"):
        validate_config(cfg)
    # from a YAML file, as a user writes it
    path = tmp_path / "c.yaml"
    path.write_text("study: t\nscenes:\n  torn_spheroid:\n    mesh: {h_mm: .nan}\n")
    with pytest.raises(ConfigError, match=r"(?s)c\.yaml: .*scenes\.torn_spheroid\.mesh\.h_mm: nan"):
        load_and_validate(path)
