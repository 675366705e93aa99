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
    ({"blend": {"ratios": [1.5, 0.2]}}, "outside [0, 1]"),
    ({"planform": {"r_tip_m": 0.3}}, "r_tip_m must be greater"),
    ({"simulate": {"aero": ["cfd"]}}, "'cfd' is not one of paper, bemt"),
])
def test_robust_bad_design_values_name_the_key(raw, needle):
    with pytest.raises(InputError) as e:
        validate(raw, "d.toml")
    assert needle in str(e.value)
    assert "\n" not in str(e.value)


def test_robust_unparsable_toml_names_file(tmp_path):
    p = tmp_path / "d.toml"
    p.write_text("[planform\nomega_rad_s = 1\n")
    with pytest.raises(InputError) as e:
        load_design(p)
    assert str(p) in str(e.value) and "not valid TOML" in str(e.value)
