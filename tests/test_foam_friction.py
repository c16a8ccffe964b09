"""constant/frictionProperties written from a card (no OpenFOAM needed)."""
from __future__ import annotations

import math

import pytest

from smcflow.errors import InputError
from smcflow.foam.dictionary import read_foam_dict
from smcflow.foam.friction import FRICTION_MODELS, friction_properties, write_friction_properties
from smcflow.foam.toolchain import expected_libraries, expected_solvers


def test_dictionary_of_each_model(tmp_path):
    assert friction_properties("frictionless") == {"frictionModel": "frictionless"}
    p = write_friction_properties(tmp_path, "evolving", 2.6e6, 31.8, -0.25)
    d = read_foam_dict(p)
    assert d["frictionModel"] == "evolving" and float(d["alphaR"]) == 31.8 and float(d["C"]) == -0.25
    assert "HK [1 -1 -1 0 0 0 0] 2600000.0;" in p.read_text()     # dimensions checked by OpenFOAM
    assert "C" not in friction_properties("frozen", 1e6, 30.0, 0.5)


@pytest.mark.parametrize("args, word", [(("sticky",), "sticky"), (("evolving", -1.0, 30.0, 0.5), "HK"),
                                        (("frozen", 1.0, 0.0), "alphaR"),
                                        (("evolving", 1.0, 30.0, math.nan), "C")])
def test_bad_input_names_the_parameter(args, word):
    with pytest.raises(InputError, match=word):
        friction_properties(*args)


def test_build_declares_the_friction_library_and_both_solvers():
    assert expected_libraries() == ("libsmcFrictionModels.so",)
    assert set(expected_solvers()) == {"smcHeleShawFoam", "smcSqueezeFoam"}
    assert FRICTION_MODELS == ("frictionless", "frozen", "evolving")
