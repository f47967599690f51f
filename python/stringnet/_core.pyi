"""Type stub for stringnet's compiled core (see cpp/bindings/module.cpp)."""

from typing import Any, ClassVar

import numpy as np
import numpy.typing as npt

Points = npt.ArrayLike  # (N, 2) real array-like
FloatArray = npt.NDArray[np.float64]

class ParameterError(ValueError): ...

class _Struct:
    fields: ClassVar[tuple[str, ...]]
    def validate(self) -> None: ...
    def as_dict(self) -> dict[str, Any]: ...

class Doublet(_Struct):
    lo: float
    hi: float
    def __init__(self, **fields: Any) -> None: ...

class Potential(_Struct):
    R_hat: float
    R_tilde: float
    mu: float
    zeta: float
    def __init__(self, **fields: Any) -> None: ...

class EnvironmentParams(_Struct):
    drag: float
    def __init__(self, **fields: Any) -> None: ...

class PairAvoidance(_Struct):
    potential: Potential
    blend: Doublet
    def __init__(self, **fields: Any) -> None: ...

class ObstacleBlend:
    levels: ClassVar[ObstacleBlend]
    distance: ClassVar[ObstacleBlend]

class ObstacleAvoidance(_Struct):
    potential: Potential
    clearance: float
    level_offsets: Doublet
    blend_over: ObstacleBlend
    distance_blend: Doublet
    def __init__(self, **fields: Any) -> None: ...

class FlockingParams(_Struct):
    radius: float
    max_accel: float
    k_goal: float
    k_goal_velocity: float
    neighbor_radius: float
    defender_sensing_radius: float
    string_sensing_radius: float
    neighbor: PairAvoidance
    defender: PairAvoidance
    string: PairAvoidance
    obstacle: ObstacleAvoidance
    def __init__(self, **fields: Any) -> None: ...

class DefenderParams(_Struct):
    radius: float
    max_accel: float
    defender: PairAvoidance
    obstacle: ObstacleAvoidance
    def __init__(self, **fields: Any) -> None: ...

class FiniteTimeParams(_Struct):
    k_ft_position: float
    k_ft_velocity: float
    alpha_velocity: float
    @property
    def alpha_position(self) -> float: ...
    def __init__(self, **fields: Any) -> None: ...

class FormationParams(_Struct):
    k_sn_position: float
    k_sn_velocity: float
    connectivity: PairAvoidance
    c0: float
    disturbance_bound: float | None
    def disturbance(self, attacker_max_accel: float) -> float: ...
    def __init__(self, **fields: Any) -> None: ...

class HerdingParams(_Struct):
    k_herd_position: float
    max_accel_herd: float | None
    herd_fraction: float
    k_route_position: float
    k_route_velocity: float
    route_input: float
    route_braking: float
    obstacle: ObstacleAvoidance
    protected_area: PairAvoidance
    def accel(self, attacker_max_accel: float) -> float: ...
    def __init__(self, **fields: Any) -> None: ...

class StringNetParams(_Struct):
    environment: EnvironmentParams
    attackers: FlockingParams
    defenders: DefenderParams
    finite_time: FiniteTimeParams
    formation: FormationParams
    herding: HerdingParams
    def __init__(self, **fields: Any) -> None: ...

class Rectangle:
    center: FloatArray
    width: float
    height: float
    def __init__(self, center: npt.ArrayLike, width: float, height: float) -> None: ...
    def validate(self) -> None: ...

class Superellipse:
    center: FloatArray
    a: float
    b: float
    n: float
    level: float
    def __init__(self, center: npt.ArrayLike, a: float, b: float, n: float, level: float) -> None: ...
    @staticmethod
    def around(rectangle: Rectangle, clearance: float) -> Superellipse: ...
    def validate(self) -> None: ...
    def distance(self, points: Points) -> FloatArray: ...
    def gradient(self, points: Points) -> FloatArray: ...
    def project(self, points: Points) -> tuple[FloatArray, FloatArray, FloatArray, npt.NDArray[np.bool_]]: ...

class Circle:
    center: FloatArray
    radius: float
    center_velocity: FloatArray
    def __init__(self, center: npt.ArrayLike, radius: float, center_velocity: npt.ArrayLike = ...) -> None: ...

class TrackingBound:
    @property
    def P(self) -> FloatArray: ...
    @property
    def c1(self) -> float: ...
    @property
    def c2(self) -> float: ...
    @property
    def c3(self) -> float: ...
    @property
    def c4(self) -> float: ...
    @property
    def bound(self) -> float: ...

def blend(doublet: Doublet, delta: npt.ArrayLike) -> Any: ...
def blend_derivative(doublet: Doublet, delta: npt.ArrayLike) -> Any: ...
def blend_coefficients(doublet: Doublet) -> list[float]: ...
def sig(x: Points, alpha: float) -> FloatArray: ...
def saturate(u: Points, u_max: float) -> FloatArray: ...
def potential_value(potential: Potential, R: npt.ArrayLike) -> Any: ...
def potential_derivative(potential: Potential, R: npt.ArrayLike) -> Any: ...
def potential_gradient(potential: Potential, r_i: Points, r_j: Points) -> FloatArray: ...
def potential_control(potential: Potential, r_i: Points, v_i: Points, r_j: Points, v_j: Points) -> FloatArray: ...
def contour_agents(superellipse: Superellipse, positions: Points, velocities: Points) -> tuple[FloatArray, FloatArray]: ...
def circle_agents(circle: Circle, positions: Points, velocities: Points) -> tuple[FloatArray, FloatArray]: ...
def string_agents(
    end0_positions: Points, end0_velocities: Points, end1_positions: Points, end1_velocities: Points, points: Points
) -> tuple[FloatArray, FloatArray, FloatArray]: ...
def blended_avoidance(
    potential: Potential, blend: Doublet, delta: npt.ArrayLike, r_i: Points, v_i: Points, r_j: Points, v_j: Points
) -> FloatArray: ...
def minimum_defenders(rho_ac: float, b_d: float, rho_sn_max: float) -> int: ...
def solve_lyapunov(A: npt.ArrayLike, Q: npt.ArrayLike) -> FloatArray: ...
def tracking_error_bound(
    k_position: float, k_velocity: float, disturbance: float, c0: float, Q: npt.ArrayLike = ...
) -> TrackingBound: ...
def peak_tracking_error(k_position: float, k_velocity: float, disturbance: float) -> float: ...
def herding_overshoot(max_accel_herd: float, drag: float) -> float: ...
def _buffer_address(points: Points) -> int: ...

class RecordOverflow:
    decimate: ClassVar[RecordOverflow]
    refuse: ClassVar[RecordOverflow]

class Integrator:
    rk4: ClassVar[Integrator]
    euler: ClassVar[Integrator]
    exact: ClassVar[Integrator]

class Phase:
    idle: ClassVar[Phase]
    gathering: ClassVar[Phase]
    formation: ClassVar[Phase]
    herding: ClassVar[Phase]

class SimulationParams(_Struct):
    dt: float
    duration: float
    integrator: Integrator
    record_every: int
    record_budget: float
    record_overflow: RecordOverflow
    def __init__(self, **fields: Any) -> None: ...

class TrackingRule:
    peak: ClassVar[TrackingRule]
    theorem: ClassVar[TrackingRule]

class GatheringRoute:
    planned: ClassVar[GatheringRoute]
    direct: ClassVar[GatheringRoute]

class FormationRoute:
    arcs: ClassVar[FormationRoute]
    direct: ClassVar[FormationRoute]

class FormationSplit:
    paper: ClassVar[FormationSplit]
    both_ends: ClassVar[FormationSplit]

class HerdingRoute:
    planned: ClassVar[HerdingRoute]
    direct: ClassVar[HerdingRoute]

class StrategyParams(_Struct):
    rho_ac: float | None
    tracking_bound: float | None
    tracking_rule: TrackingRule
    rho_sn: float | None
    rho_sn_max: float | None
    rho_df_s: float | None
    rho_df_g: float | None
    d_ac_max: float | None
    epsilon: float | None
    b_close: float
    replan_period: float
    gathering_route: GatheringRoute
    path_clearance: float
    path_input: float
    path_fillet: float
    path_corner_cut: float
    gathering_lead: float
    gathering_step: float
    formation_route: FormationRoute
    formation_split: FormationSplit
    herding_route: HerdingRoute
    def __init__(self, **fields: Any) -> None: ...

class StringModel:
    barrier: ClassVar[StringModel]
    sensed: ClassVar[StringModel]

class StringsParams(_Struct):
    model: StringModel
    def __init__(self, **fields: Any) -> None: ...

class SensingParams(_Struct):
    position_noise: float
    velocity_noise: float
    seed: int
    def __init__(self, **fields: Any) -> None: ...

class Disc:
    center: FloatArray
    radius: float
    def __init__(self, center: npt.ArrayLike, radius: float) -> None: ...

class Scenario:
    simulation: SimulationParams
    params: StringNetParams
    protected_area: Disc
    safe_area: Disc
    obstacles: list[Rectangle]
    attacker_positions: FloatArray
    attacker_velocities: FloatArray
    defender_positions: FloatArray
    defender_velocities: FloatArray
    sensing_radius: float
    sensing: SensingParams
    strategy: StrategyParams
    strings: StringsParams
    def validate(self) -> None: ...
    def __copy__(self) -> Scenario: ...
    def __deepcopy__(self, memo: dict) -> Scenario: ...

class Derived:
    v_ma: float
    v_md: float
    rho_ac: float
    b_d_theorem: float
    b_d_peak: float
    b_d: float
    rho_sn: float
    rho_sn_max: float
    rho_df_s: float
    rho_df_g: float
    d_ac_max: float
    epsilon: float
    b_close: float
    u_md_h: float
    rho_bar: float
    herd_clearance: float
    n_d_min: int
    def as_dict(self) -> dict[str, float]: ...

class Simulator:
    def __init__(self, scenario: Scenario) -> None: ...
    def step(self) -> bool: ...
    time: float
    phase: Phase
    outcome: str
    attacker_positions: FloatArray
    attacker_velocities: FloatArray
    defender_positions: FloatArray
    defender_velocities: FloatArray
    derived: Derived

def derive(scenario: Scenario) -> Derived: ...
def broken_assumptions(scenario: Scenario, derived: Derived) -> list[str]: ...
def run(scenario: Scenario, record: bool = True) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]: ...
def run_batch(scenarios: list[Scenario], threads: int = 1) -> list[dict[str, Any]]: ...
def integrate(method: Integrator, drag: float, dt: float, r: Points, v: Points, u: Points) -> tuple[FloatArray, FloatArray]: ...
def crosses_string(attacker_start: npt.ArrayLike, attacker_end: npt.ArrayLike, end0_start: npt.ArrayLike,
                   end0_end: npt.ArrayLike, end1_start: npt.ArrayLike, end1_end: npt.ArrayLike) -> bool: ...
def min_cost_assignment(cost: npt.ArrayLike) -> list[int]: ...
def shortest_path(start: npt.ArrayLike, goal: npt.ArrayLike, obstacles: list[Rectangle], margin: float) -> FloatArray: ...
