"""Design-file validation: defaults, unknown keys and wrong types are named."""

import pytest

from airfoil_tool.designcfg import SCHEMA, load_design, validate
from airfoil_tool.errors import InputError


def test_invariant_bundled_paper_design_equals_schema_defaults():
    # the bundled file spells out the paper's design; every value must equal the schema default
    cfg = load_design(None)
    for sec, keys in SCHEMA.items():
        for key, (_, default) in keys.items():
            if sec == "design":
                continue
            v = cfg[sec][key]
            if isinstance(default, list):
                assert [float(x) if not isinstance(x, str) else x for x in v] == \
                       [float(x) if not isinstance(x, str) else x for x in default], (sec, key)
            else:
                assert v == default, (sec, key)


@pytest.mark.parametrize("raw, needle", [
    ({"planform": {"omega": 9}}, "unknown key 'omega'"),
    ({"planfrom": {}}, "unknown section [planfrom]"),
    ({"planform": {"omega_rad_s": "fast"}}, "[planform] omega_rad_s: expected a number"),
    ({"planform": {"wings": 4.5}}, "[planform] wings: expected a whole number"),
    ({"score": {"weights": [0.5, 0.5]}}, "[score] weights: expected 3 values"),
    ({"score": {"cpmin": "maybe"}}, "'maybe' is not one of reward, penalize"),
    ({"planform": {"omega_rad_s": float("inf")}}, "[planform] omega_rad_s: expected a finite number"),
    ({"simulate": {"aero": ["cfd"]}}, "'cfd' is not one of paper, bemt"),
])
def test_robust_bad_design_values_name_the_file_and_key(raw, needle):
    with pytest.raises(InputError) as e:
        validate(raw, "d.toml")
    assert str(e.value).startswith("d.toml: ")
    assert needle in str(e.value)
    assert "\n" not in str(e.value)


def test_robust_unparsable_toml_names_file(tmp_path):
    p = tmp_path / "d.toml"
    p.write_text("[planform\nomega_rad_s = 1\n")
    with pytest.raises(InputError) as e:
        load_design(p)
    assert str(p) in str(e.value) and "not valid TOML" in str(e.value)


def test_robust_wrong_type_in_a_design_file_names_that_file(tmp_path):
    p = tmp_path / "d.toml"
    p.write_text('[planform]\nomega_rad_s = "fast"\n')
    with pytest.raises(InputError) as e:
        load_design(p)
    assert str(e.value) == f"{p}: [planform] omega_rad_s: expected a number, got 'fast'"


def test_invariant_wing_count_is_left_to_the_vehicle_by_default():
    # the schema has no wing count of its own, and the paper's design file does not set one
    assert SCHEMA["planform"]["wings"][1] is None
    assert load_design(None)["planform"]["wings"] is None
    assert validate({"planform": {"wings": 2}})["planform"]["wings"] == 2


def test_invariant_with_values_checks_the_new_value_and_keeps_the_original():
    cfg = load_design(None)
    off = cfg.with_values({"planform": {"match_spin": False}})
    assert off["planform"]["match_spin"] is False and cfg["planform"]["match_spin"] is True
    with pytest.raises(InputError, match=r"\[planform\] match_spin: expected true or false"):
        cfg.with_values({"planform": {"match_spin": "yes"}})


def test_invariant_the_default_design_matches_the_spin_and_checks_its_design_point():
    # the paper's open chain is opt-in: the default redesigns at the flown spin rate
    assert SCHEMA["planform"]["match_spin"][1] is True
    c = load_design(None)["checks"]
    assert (c["spin_tolerance"], c["lift_tolerance"], c["alpha_tolerance_deg"]) == (0.02, 0.05, 0.5)
    assert c["alpha_twist_limited"] is False


@pytest.mark.parametrize("key", ["spin_tolerance", "lift_tolerance", "alpha_tolerance_deg"])
@pytest.mark.parametrize("value", [0, -0.1])
def test_robust_a_check_tolerance_must_be_positive_and_names_its_key(key, value):
    with pytest.raises(InputError) as e:
        validate({"checks": {key: value}}, "d.toml")
    assert str(e.value) == f"d.toml: [checks] {key} must be > 0"


def test_robust_an_unknown_check_key_is_named():
    with pytest.raises(InputError, match=r"\[checks\] unknown key 'spin_tol'"):
        validate({"checks": {"spin_tol": 0.1}}, "d.toml")


def test_invariant_report_label_is_never_an_absolute_path(tmp_path):
    assert load_design(None).label == "data/designs/paper.toml"
    p = tmp_path / "mine.toml"
    p.write_text("")
    assert load_design(p).label == "mine.toml"
