"""The compiled module is there, and every public binding is exercised somewhere."""

import ast
import pathlib

import stringnet
from stringnet import _core


def test_core_is_the_compiled_private_module():
    assert pathlib.Path(_core.__file__).suffix in {".so", ".pyd"}
    assert stringnet.Potential is _core.Potential


def test_parameter_error_is_a_value_error():
    assert issubclass(stringnet.ParameterError, ValueError)


def _names_used_in_code(source: str) -> set[str]:
    """Every name and attribute the code uses, and every name it imports: comments and
    strings do not count."""
    used = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Name):
            used.add(node.id)
        elif isinstance(node, ast.Attribute):
            used.add(node.attr)
        elif isinstance(node, ast.alias):
            used.add(node.name.split(".")[-1])
    return used


def test_every_binding_is_used_by_a_test():
    public = {name for name in dir(_core) if not name.startswith("__")}
    here = pathlib.Path(__file__).parent
    used = set().union(*(_names_used_in_code(p.read_text()) for p in here.glob("test_*.py")
                         if p.name != pathlib.Path(__file__).name))
    missing = sorted(public - used)
    assert not missing, f"bindings no test calls: {missing}"
    for method in ("set_defenders", "set_attackers", "step", "summary"):  # the bridge's stepping API
        assert method in used, method
    python_api = {"seeded_variant", "ScenarioError", "bundled_scenario", "load_scenario", "scenario_from_dict",
                  "SimulationResult", "simulate", "saturation_notes", "RATIO_NAMES", "PHASE_NAMES"}
    assert set(stringnet.__all__) == (public - {"_buffer_address"}) | python_api
