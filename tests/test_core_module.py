"""The compiled module is there, and every public binding is exercised somewhere."""

import pathlib
import re

import stringnet
from stringnet import _core


def test_core_is_the_compiled_private_module():
    assert pathlib.Path(_core.__file__).suffix in {".so", ".pyd"}
    assert stringnet.Potential is _core.Potential


def test_parameter_error_is_a_value_error():
    assert issubclass(stringnet.ParameterError, ValueError)


def test_every_binding_is_covered_by_a_test():
    public = {name for name in dir(_core) if not name.startswith("__")}
    here = pathlib.Path(__file__).parent
    text = "\n".join(p.read_text() for p in here.glob("test_*.py") if p.name != pathlib.Path(__file__).name)
    missing = sorted(name for name in public if not re.search(rf"\b{re.escape(name)}\b", text))
    assert not missing, f"bindings without a test: {missing}"
    python_api = {"seeded_variant", "ScenarioError", "bundled_scenario", "load_scenario", "scenario_from_dict",
                  "SimulationResult", "simulate", "saturation_notes", "RATIO_NAMES", "PHASE_NAMES"}
    assert set(stringnet.__all__) == (public - {"_buffer_address"}) | python_api
