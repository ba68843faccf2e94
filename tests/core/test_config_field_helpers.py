"""core.config's field helpers used at run time (a config class made inside a function, as a plugin
would), so every helper's default and metadata is exercised after import, and tuple fields of any
length, one included, validate element by element.
"""

from __future__ import annotations

import dataclasses

import pytest

from navzoo.core.config import bounded, build_config, choice, describe, flag, validate_fields


def make_config_class():
    @dataclasses.dataclass(frozen=True)
    class Plugin:
        gain: float = bounded(1.5, 0.0, 3.0, "a gain")
        scale: tuple = bounded((2,), 1, 4, "a one-element integer tuple")
        kind: str = choice("fast", ["fast", "slow"], "a kind")
        verbose: bool = flag(True, "talk more")

        def __post_init__(self):
            validate_fields(self)

    return Plugin


def test_field_helpers_record_default_range_choices_and_doc():
    cls = make_config_class()
    fields = {f.name: f for f in dataclasses.fields(cls)}
    assert (fields["gain"].default, dict(fields["gain"].metadata)) == (1.5, {"range": (0.0, 3.0), "doc": "a gain"})
    assert dict(fields["kind"].metadata) == {"choices": ("fast", "slow"), "doc": "a kind"}
    assert fields["kind"].default == "fast"
    assert (fields["verbose"].default, dict(fields["verbose"].metadata)) == (True, {"doc": "talk more"})
    assert describe(cls).splitlines()[2:] == [
        "| `gain` | `1.5` | [0.0, 3.0] | a gain |",
        "| `scale` | `(2,)` | [1, 4] | a one-element integer tuple |",
        "| `kind` | `'fast'` | fast, slow | a kind |",
        "| `verbose` | `True` | True, False | talk more |",
    ]
    c = build_config(cls)
    assert (c.gain, c.scale, c.kind, c.verbose) == (1.5, (2,), "fast", True)


def test_a_one_element_tuple_field_validates_its_element():
    cls = make_config_class()
    c = build_config(cls, {"scale": [3.0]})
    assert c.scale == (3,) and type(c.scale[0]) is int
    with pytest.raises(ValueError, match=r"^scale=5 is out of range; allowed range is \[1, 4\]$"):
        build_config(cls, {"scale": (5,)})
    with pytest.raises(ValueError, match=r"^scale=\(1, 2\) must be a sequence of 1 numbers in \[1, 4\]$"):
        build_config(cls, {"scale": (1, 2)})
    with pytest.raises(ValueError, match=r"^kind='medium' is not one of \['fast', 'slow'\]$"):
        build_config(cls, {"kind": "medium"})
    with pytest.raises(ValueError, match=r"^verbose='yes' must be True or False$"):
        build_config(cls, {"verbose": "yes"})
