import copy

import numpy as np
import pytest

import stringnet as sn

STRUCTS = [sn.Doublet, sn.Potential, sn.EnvironmentParams, sn.PairAvoidance, sn.ObstacleAvoidance, sn.FlockingParams,
           sn.DefenderParams, sn.FiniteTimeParams, sn.FormationParams, sn.HerdingParams, sn.StringNetParams]


@pytest.mark.parametrize("cls", STRUCTS, ids=lambda c: c.__name__)
def test_defaults_are_valid_and_round_trip_by_keyword(cls):
    default = cls()
    default.validate()
    values = {name: getattr(default, name) for name in cls.fields}
    again = cls(**values)
    assert again.as_dict() == default.as_dict()
    assert repr(again).startswith(cls.__name__ + "(")
    assert copy.deepcopy(default).as_dict() == default.as_dict()
    with pytest.raises(TypeError, match=f"{cls.__name__}: unknown field 'no_such_field'"):
        cls(no_such_field=1)


def test_reference_calibrated_defaults():
    p = sn.StringNetParams()
    assert (p.attackers.radius, p.defenders.radius) == (0.5, 0.5)
    assert p.attackers.max_accel / p.environment.drag == pytest.approx(6.0)  # v_ma
    assert p.defenders.max_accel / p.environment.drag == pytest.approx(12.27, abs=0.01)
    assert p.finite_time.alpha_position == pytest.approx(0.818, abs=1e-3)
    # u_md^h = 0.7 u_ma (REFERENCE_VALUES.md), derived from the attackers unless given
    assert p.herding.max_accel_herd is None and p.herding.herd_fraction == 0.7
    assert p.herding.accel(9.0) == pytest.approx(6.3) and p.herding.accel(5.0) == pytest.approx(3.5)
    assert sn.HerdingParams(max_accel_herd=2.0).accel(9.0) == 2.0
    assert p.formation.disturbance_bound is None and p.formation.disturbance(9.0) == 18.0


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: sn.EnvironmentParams(drag=-1.0), r"EnvironmentParams\.drag = -1: must be positive"),
        (lambda: sn.EnvironmentParams(drag=np.nan), r"drag = nan: must be a finite number"),
        (lambda: sn.FlockingParams(max_accel=np.inf), r"FlockingParams\.max_accel = inf: must be a finite number"),
        (lambda: sn.FlockingParams(radius=0.0), r"FlockingParams\.radius = 0: must be positive"),
        (lambda: sn.DefenderParams(max_accel=0.0), r"DefenderParams\.max_accel = 0"),
        (lambda: sn.FiniteTimeParams(alpha_velocity=1.2), r"alpha_velocity = 1\.2: must be in the open interval \(0, 1\)"),
        (lambda: sn.FiniteTimeParams(alpha_velocity=0.0), r"alpha_velocity = 0"),
        (lambda: sn.FormationParams(k_sn_velocity=-1.0), r"FormationParams\.k_sn_velocity"),
        (lambda: sn.FormationParams(disturbance_bound=-1.0), r"FormationParams\.disturbance_bound"),
        (lambda: sn.HerdingParams(k_herd_position=0.0), r"HerdingParams\.k_herd_position"),
        (lambda: sn.PairAvoidance(blend=sn.Doublet(lo=0, hi=100)), r"R_hat \+ R_tilde = 3: must be greater than PairAvoidance\.blend\.hi"),
        (lambda: sn.ObstacleAvoidance(clearance=-1.0), r"ObstacleAvoidance\.clearance = -1: must be positive"),
        (lambda: sn.StringNetParams(defenders=sn.DefenderParams(radius=0.6)),
         r"defenders\.radius = 0\.6: must be at most StringNetParams\.attackers\.radius \(0\.5\)"),
        (lambda: sn.StringNetParams(herding=sn.HerdingParams(max_accel_herd=9.0)),
         r"herding\.max_accel_herd = 9: must be less than StringNetParams\.attackers\.max_accel \(9\)"),
    ],
)
def test_bad_values_raise_value_error_naming_field_and_rule(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_nested_fields_are_live_and_validated_on_use():
    p = sn.StringNetParams()
    p.attackers.neighbor.potential.R_tilde = 3.0  # breaks R_tilde > R_hat = 6
    assert p.attackers.neighbor.potential.R_tilde == 3.0
    with pytest.raises(sn.ParameterError, match=r"StringNetParams\.attackers\.neighbor\.potential\.R_tilde = 3"):
        p.validate()


@pytest.mark.parametrize("value, got", [("6", "got '6'"), (True, "got a boolean"), (None, "got None")])
def test_a_boolean_or_string_is_not_a_number(value, got):
    with pytest.raises(TypeError, match=rf"^Potential\.R_hat: must be a number, {got}$"):
        sn.Potential(R_hat=value)
    p = sn.FormationParams()
    with pytest.raises(TypeError, match=r"^FormationParams\.disturbance_bound: must be a number, got a boolean$"):
        p.disturbance_bound = False
    p.disturbance_bound = None  # an optional field takes None (derived)
    assert p.disturbance_bound is None
    s = sn.SimulationParams()
    with pytest.raises(TypeError, match=r"^SimulationParams\.record_every: must be an integer, got 2\.5$"):
        s.record_every = 2.5
