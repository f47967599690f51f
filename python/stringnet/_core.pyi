"""
stringnet's C++ core (private; use the stringnet package).
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['AttackerStrategy', 'Circle', 'DefenderParams', 'Derived', 'Disc', 'Doublet', 'DragModel', 'EXACT_SPLIT_CHILDREN', 'EnvironmentParams', 'FiniteTimeParams', 'FlockingParams', 'FormationParams', 'FormationRoute', 'FormationSplit', 'GatheringRoute', 'HerdingParams', 'HerdingRoute', 'Integrator', 'LineSplit', 'ObstacleAvoidance', 'ObstacleBlend', 'PairAvoidance', 'ParameterError', 'Phase', 'Potential', 'RecordOverflow', 'Rectangle', 'SafetyParams', 'Scenario', 'SensingParams', 'SimulationParams', 'Simulator', 'SplitParams', 'SplitTrigger', 'StrategyParams', 'StringModel', 'StringNetParams', 'StringsParams', 'Superellipse', 'SwarmsParams', 'TeamPlan', 'Teams', 'TrackingBound', 'TrackingRule', 'assign_teams', 'blend', 'blend_coefficients', 'blend_derivative', 'blended_avoidance', 'broken_assumptions', 'circle_agents', 'cluster_attackers', 'contour_agents', 'crosses_string', 'defenders_needed', 'derive', 'given_up', 'herding_overshoot', 'integrate', 'min_cost_assignment', 'minimum_defenders', 'net_defenders', 'peak_tracking_error', 'potential_control', 'potential_derivative', 'potential_gradient', 'potential_value', 'run', 'run_batch', 'safe_area_holds_net', 'saturate', 'shortest_path', 'sig', 'solve_lyapunov', 'split_line', 'string_agents', 'tracking_error_bound']
class ParameterError(ValueError):
    pass
class Doublet:
    """
    Blending doublet (lo, hi) of eq. (1): sigma = 1 at and below lo, 0 at and above hi.
    """
    fields: typing.ClassVar[tuple] = ('lo', 'hi')
    def __copy__(self) -> Doublet:
        ...
    def __deepcopy__(self, memo: dict) -> Doublet:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def hi(self) -> float:
        """
        upper end (sigma = 0)
        """
    @hi.setter
    def hi(self, arg1: typing.Any) -> None:
        ...
    @property
    def lo(self) -> float:
        """
        lower end (sigma = 1)
        """
    @lo.setter
    def lo(self, arg1: typing.Any) -> None:
        ...
class Potential:
    """
    Potential V(R; R_hat, R_tilde) and the gains of u_p (eqs. potential_function1, potential_function_control).
    """
    fields: typing.ClassVar[tuple] = ('R_hat', 'R_tilde', 'mu', 'zeta')
    def __copy__(self) -> Potential:
        ...
    def __deepcopy__(self, memo: dict) -> Potential:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def R_hat(self) -> float:
        """
        safety distance [m]
        """
    @R_hat.setter
    def R_hat(self, arg1: typing.Any) -> None:
        ...
    @property
    def R_tilde(self) -> float:
        """
        desired gap beyond R_hat [m]; V's minimum ln 2 is at R_hat + R_tilde
        """
    @R_tilde.setter
    def R_tilde(self, arg1: typing.Any) -> None:
        ...
    @property
    def mu(self) -> float:
        """
        gain on -grad V [m^2/s^2]
        """
    @mu.setter
    def mu(self, arg1: typing.Any) -> None:
        ...
    @property
    def zeta(self) -> float:
        """
        gain on the relative velocity [1/s]
        """
    @zeta.setter
    def zeta(self, arg1: typing.Any) -> None:
        ...
class DragModel:
    """
    The drag F(v) in v' = u - F(v).
    
    Members:
    
      linear
    
      quadratic
    """
    __members__: typing.ClassVar[dict[str, DragModel]]
    linear: typing.ClassVar[DragModel]
    quadratic: typing.ClassVar[DragModel]
    @typing.overload
    def __eq__(self, other: DragModel) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: DragModel) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class EnvironmentParams:
    """
    The environment: the drag, linear (C_d v) or quadratic (C_d |v| v).
    """
    fields: typing.ClassVar[tuple] = ('drag', 'drag_model')
    def __copy__(self) -> EnvironmentParams:
        ...
    def __deepcopy__(self, memo: dict) -> EnvironmentParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def top_speed(self, max_accel: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        The top speed under an input bound [m/s].
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def drag(self) -> float:
        """
        C_d [1/s] (linear) or [1/m] (quadratic)
        """
    @drag.setter
    def drag(self, arg1: typing.Any) -> None:
        ...
    @property
    def drag_model(self) -> DragModel:
        """
        linear (the paper's) or quadratic (the authors' later work)
        """
    @drag_model.setter
    def drag_model(self, arg0: DragModel) -> None:
        ...
class PairAvoidance:
    """
    Avoidance term blended over a Euclidean distance.
    """
    fields: typing.ClassVar[tuple] = ('potential', 'blend')
    def __copy__(self) -> PairAvoidance:
        ...
    def __deepcopy__(self, memo: dict) -> PairAvoidance:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def blend(self) -> Doublet:
        """
        blending doublet [m]
        """
    @blend.setter
    def blend(self, arg0: Doublet) -> None:
        ...
    @property
    def potential(self) -> Potential:
        """
        the pair's potential and gains
        """
    @potential.setter
    def potential(self, arg0: Potential) -> None:
        ...
class ObstacleBlend:
    """
    What an obstacle term blends over.
    
    Members:
    
      levels
    
      distance
    """
    __members__: typing.ClassVar[dict[str, ObstacleBlend]]
    distance: typing.ClassVar[ObstacleBlend]
    levels: typing.ClassVar[ObstacleBlend]
    @typing.overload
    def __eq__(self, other: ObstacleBlend) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ObstacleBlend) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ObstacleAvoidance:
    """
    Avoidance term toward beta/delta-agents on superelliptic obstacle contours.
    """
    fields: typing.ClassVar[tuple] = ('potential', 'clearance', 'level_offsets', 'blend_over', 'distance_blend')
    def __copy__(self) -> ObstacleAvoidance:
        ...
    def __deepcopy__(self, memo: dict) -> ObstacleAvoidance:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def blend_over(self) -> ObstacleBlend:
        """
        levels (superelliptic, the paper) or distance (from the contour)
        """
    @blend_over.setter
    def blend_over(self, arg0: ObstacleBlend) -> None:
        ...
    @property
    def clearance(self) -> float:
        """
        contour's clearance around the rectangle [m]
        """
    @clearance.setter
    def clearance(self, arg1: typing.Any) -> None:
        ...
    @property
    def distance_blend(self) -> Doublet:
        """
        blending distances from the contour [m]
        """
    @distance_blend.setter
    def distance_blend(self, arg0: Doublet) -> None:
        ...
    @property
    def level_offsets(self) -> Doublet:
        """
        blending levels above xi^m [-]
        """
    @level_offsets.setter
    def level_offsets(self, arg0: Doublet) -> None:
        ...
    @property
    def potential(self) -> Potential:
        """
        potential and gains toward the contour agent
        """
    @potential.setter
    def potential(self, arg0: Potential) -> None:
        ...
class AttackerStrategy:
    """
    The attackers' plan: the paper's flock, or a swarm that splits on purpose.
    
    Members:
    
      flock
    
      split
    """
    __members__: typing.ClassVar[dict[str, AttackerStrategy]]
    flock: typing.ClassVar[AttackerStrategy]
    split: typing.ClassVar[AttackerStrategy]
    @typing.overload
    def __eq__(self, other: AttackerStrategy) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: AttackerStrategy) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class SplitTrigger:
    """
    When a splitting swarm splits.
    
    Members:
    
      distance
    
      detection
    
      net
    """
    __members__: typing.ClassVar[dict[str, SplitTrigger]]
    detection: typing.ClassVar[SplitTrigger]
    distance: typing.ClassVar[SplitTrigger]
    net: typing.ClassVar[SplitTrigger]
    @typing.overload
    def __eq__(self, other: SplitTrigger) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: SplitTrigger) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class SplitParams:
    """
    The adversary that splits (strategy = split).
    """
    fields: typing.ClassVar[tuple] = ('groups', 'trigger', 'distance', 'aim_spread', 'flank')
    def __copy__(self) -> SplitParams:
        ...
    def __deepcopy__(self, memo: dict) -> SplitParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def aim_spread(self) -> float:
        """
        the groups' aim points on P's boundary, over +- this about the swarm's bearing [rad]
        """
    @aim_spread.setter
    def aim_spread(self, arg1: typing.Any) -> None:
        ...
    @property
    def distance(self) -> float:
        """
        the distance trigger: a defender this near some attacker [m]
        """
    @distance.setter
    def distance(self, arg1: typing.Any) -> None:
        ...
    @property
    def flank(self) -> float:
        """
        each group first to a point halfway to P, up to this far beside the swarm's line (0: straight) [m]
        """
    @flank.setter
    def flank(self, arg1: typing.Any) -> None:
        ...
    @property
    def groups(self) -> int:
        """
        how many groups it parts into [-]
        """
    @groups.setter
    def groups(self, arg1: typing.Any) -> None:
        ...
    @property
    def trigger(self) -> SplitTrigger:
        """
        distance (a defender this near), detection (the defence's), net (a string within sensing)
        """
    @trigger.setter
    def trigger(self, arg0: SplitTrigger) -> None:
        ...
class FlockingParams:
    """
    The attackers' flocking controller (eqs. att_flock_control1-3).
    """
    fields: typing.ClassVar[tuple] = ('radius', 'max_accel', 'k_goal', 'k_goal_velocity', 'neighbor_radius', 'defender_sensing_radius', 'string_sensing_radius', 'neighbor', 'defender', 'string', 'obstacle', 'strategy', 'split')
    def __copy__(self) -> FlockingParams:
        ...
    def __deepcopy__(self, memo: dict) -> FlockingParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def defender(self) -> PairAvoidance:
        """
        defender avoidance (eq. att_flock_control2)
        """
    @defender.setter
    def defender(self, arg0: PairAvoidance) -> None:
        ...
    @property
    def defender_sensing_radius(self) -> float:
        """
        rho_a^s for defenders [m]
        """
    @defender_sensing_radius.setter
    def defender_sensing_radius(self, arg1: typing.Any) -> None:
        ...
    @property
    def k_goal(self) -> float:
        """
        k_a^r toward r_p [1/s^2]
        """
    @k_goal.setter
    def k_goal(self, arg1: typing.Any) -> None:
        ...
    @property
    def k_goal_velocity(self) -> float:
        """
        the goal term's velocity feedback [1/s]
        """
    @k_goal_velocity.setter
    def k_goal_velocity(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_accel(self) -> float:
        """
        u_ma [m/s^2]
        """
    @max_accel.setter
    def max_accel(self, arg1: typing.Any) -> None:
        ...
    @property
    def neighbor(self) -> PairAvoidance:
        """
        V_ai^ai' over G_a, blended
        """
    @neighbor.setter
    def neighbor(self, arg0: PairAvoidance) -> None:
        ...
    @property
    def neighbor_radius(self) -> float:
        """
        G_a: neighbours closer than this [m]
        """
    @neighbor_radius.setter
    def neighbor_radius(self, arg1: typing.Any) -> None:
        ...
    @property
    def obstacle(self) -> ObstacleAvoidance:
        """
        obstacle avoidance via beta-agents
        """
    @obstacle.setter
    def obstacle(self, arg0: ObstacleAvoidance) -> None:
        ...
    @property
    def radius(self) -> float:
        """
        rho_a [m]
        """
    @radius.setter
    def radius(self, arg1: typing.Any) -> None:
        ...
    @property
    def split(self) -> SplitParams:
        """
        the splitting adversary's parameters
        """
    @split.setter
    def split(self, arg0: SplitParams) -> None:
        ...
    @property
    def strategy(self) -> AttackerStrategy:
        """
        flock (the paper's) or split (parts into groups once it senses the defenders)
        """
    @strategy.setter
    def strategy(self, arg0: AttackerStrategy) -> None:
        ...
    @property
    def string(self) -> PairAvoidance:
        """
        string avoidance (eq. att_flock_control3)
        """
    @string.setter
    def string(self, arg0: PairAvoidance) -> None:
        ...
    @property
    def string_sensing_radius(self) -> float:
        """
        sensing radius for strings [m]
        """
    @string_sensing_radius.setter
    def string_sensing_radius(self, arg1: typing.Any) -> None:
        ...
class DefenderParams:
    """
    The defenders' bodies and collision avoidance u_col.
    """
    fields: typing.ClassVar[tuple] = ('radius', 'max_accel', 'defender', 'obstacle')
    def __copy__(self) -> DefenderParams:
        ...
    def __deepcopy__(self, memo: dict) -> DefenderParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def defender(self) -> PairAvoidance:
        """
        inter-defender avoidance
        """
    @defender.setter
    def defender(self, arg0: PairAvoidance) -> None:
        ...
    @property
    def max_accel(self) -> float:
        """
        u_md [m/s^2]
        """
    @max_accel.setter
    def max_accel(self, arg1: typing.Any) -> None:
        ...
    @property
    def obstacle(self) -> ObstacleAvoidance:
        """
        obstacle avoidance via delta-agents
        """
    @obstacle.setter
    def obstacle(self, arg0: ObstacleAvoidance) -> None:
        ...
    @property
    def radius(self) -> float:
        """
        rho_d [m]
        """
    @radius.setter
    def radius(self, arg1: typing.Any) -> None:
        ...
class FiniteTimeParams:
    """
    The finite-time tracker of eq. (def_control1).
    """
    fields: typing.ClassVar[tuple] = ('k_ft_position', 'k_ft_velocity', 'alpha_velocity')
    def __copy__(self) -> FiniteTimeParams:
        ...
    def __deepcopy__(self, memo: dict) -> FiniteTimeParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def alpha_position(self) -> float:
        """
        alpha1 = alpha2 / (2 - alpha2)
        """
    @property
    def alpha_velocity(self) -> float:
        """
        alpha2 in (0, 1)
        """
    @alpha_velocity.setter
    def alpha_velocity(self, arg1: typing.Any) -> None:
        ...
    @property
    def k_ft_position(self) -> float:
        """
        k1
        """
    @k_ft_position.setter
    def k_ft_position(self, arg1: typing.Any) -> None:
        ...
    @property
    def k_ft_velocity(self) -> float:
        """
        k2
        """
    @k_ft_velocity.setter
    def k_ft_velocity(self, arg1: typing.Any) -> None:
        ...
class FormationParams:
    """
    The linear StringNet formation tracker of eq. (def_control2) and Theorem 1.
    """
    fields: typing.ClassVar[tuple] = ('k_sn_position', 'k_sn_velocity', 'connectivity', 'c0', 'disturbance_bound')
    def __copy__(self) -> FormationParams:
        ...
    def __deepcopy__(self, memo: dict) -> FormationParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def disturbance(self, attacker_max_accel: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        The disturbance bound in use.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def c0(self) -> float:
        """
        Theorem 1's c0 in (0, 1)
        """
    @c0.setter
    def c0(self, arg1: typing.Any) -> None:
        ...
    @property
    def connectivity(self) -> PairAvoidance:
        """
        delta-agent on the attackers' connectivity region
        """
    @connectivity.setter
    def connectivity(self, arg0: PairAvoidance) -> None:
        ...
    @property
    def disturbance_bound(self) -> float | None:
        """
        bound on ||v_ac'|| [m/s^2]; None: 2 u_ma
        """
    @disturbance_bound.setter
    def disturbance_bound(self, arg1: typing.Any) -> None:
        ...
    @property
    def k_sn_position(self) -> float:
        """
        k1 [1/s^2]
        """
    @k_sn_position.setter
    def k_sn_position(self, arg1: typing.Any) -> None:
        ...
    @property
    def k_sn_velocity(self) -> float:
        """
        k2 [1/s]
        """
    @k_sn_velocity.setter
    def k_sn_velocity(self, arg1: typing.Any) -> None:
        ...
class HerdingParams:
    """
    The herding virtual agent of eq. (def_des_control3).
    """
    fields: typing.ClassVar[tuple] = ('k_herd_position', 'k_herd_velocity', 'max_accel_herd', 'herd_fraction', 'k_route_position', 'k_route_velocity', 'route_input', 'route_braking', 'obstacle', 'protected_area')
    def __copy__(self) -> HerdingParams:
        ...
    def __deepcopy__(self, memo: dict) -> HerdingParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def accel(self, attacker_max_accel: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        The u_md^h in use.
        """
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def herd_fraction(self) -> float:
        """
        u_md^h over u_ma when max_accel_herd is None
        """
    @herd_fraction.setter
    def herd_fraction(self, arg1: typing.Any) -> None:
        ...
    @property
    def k_herd_position(self) -> float:
        """
        k1 [1/s^2]
        """
    @k_herd_position.setter
    def k_herd_position(self, arg1: typing.Any) -> None:
        ...
    @property
    def k_herd_velocity(self) -> float:
        """
        velocity feedback on the goal term [1/s] (0: the paper's)
        """
    @k_herd_velocity.setter
    def k_herd_velocity(self, arg1: typing.Any) -> None:
        ...
    @property
    def k_route_position(self) -> float:
        """
        route tracker's position gain [1/s^2]
        """
    @k_route_position.setter
    def k_route_position(self, arg1: typing.Any) -> None:
        ...
    @property
    def k_route_velocity(self) -> float:
        """
        route tracker's velocity gain [1/s]
        """
    @k_route_velocity.setter
    def k_route_velocity(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_accel_herd(self) -> float | None:
        """
        u_md^h < u_ma [m/s^2]; None: herd_fraction u_ma
        """
    @max_accel_herd.setter
    def max_accel_herd(self, arg1: typing.Any) -> None:
        ...
    @property
    def obstacle(self) -> ObstacleAvoidance:
        """
        obstacle avoidance of the virtual agent (clearance: margin beyond the footprint)
        """
    @obstacle.setter
    def obstacle(self, arg0: ObstacleAvoidance) -> None:
        ...
    @property
    def protected_area(self) -> PairAvoidance:
        """
        keeping the formation off the protected area
        """
    @protected_area.setter
    def protected_area(self, arg0: PairAvoidance) -> None:
        ...
    @property
    def route_braking(self) -> float:
        """
        the route's largest deceleration [m/s^2]
        """
    @route_braking.setter
    def route_braking(self, arg1: typing.Any) -> None:
        ...
    @property
    def route_input(self) -> float:
        """
        the share of u_md^h the route's reference asks [-]
        """
    @route_input.setter
    def route_input(self, arg1: typing.Any) -> None:
        ...
class StringNetParams:
    """
    All controllers' parameters, with the rules that tie them.
    """
    fields: typing.ClassVar[tuple] = ('environment', 'attackers', 'defenders', 'finite_time', 'formation', 'herding')
    def __copy__(self) -> StringNetParams:
        ...
    def __deepcopy__(self, memo: dict) -> StringNetParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def attackers(self) -> FlockingParams:
        """
        FlockingParams
        """
    @attackers.setter
    def attackers(self, arg0: FlockingParams) -> None:
        ...
    @property
    def defenders(self) -> DefenderParams:
        """
        DefenderParams
        """
    @defenders.setter
    def defenders(self, arg0: DefenderParams) -> None:
        ...
    @property
    def environment(self) -> EnvironmentParams:
        """
        EnvironmentParams
        """
    @environment.setter
    def environment(self, arg0: EnvironmentParams) -> None:
        ...
    @property
    def finite_time(self) -> FiniteTimeParams:
        """
        FiniteTimeParams
        """
    @finite_time.setter
    def finite_time(self, arg0: FiniteTimeParams) -> None:
        ...
    @property
    def formation(self) -> FormationParams:
        """
        FormationParams
        """
    @formation.setter
    def formation(self, arg0: FormationParams) -> None:
        ...
    @property
    def herding(self) -> HerdingParams:
        """
        HerdingParams
        """
    @herding.setter
    def herding(self, arg0: HerdingParams) -> None:
        ...
class Rectangle:
    """
    Axis-aligned rectangle {|x - x_o| <= w/2, |y - y_o| <= h/2}.
    """
    def __init__(self, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], width: typing.SupportsFloat | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def validate(self) -> None:
        ...
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @center.setter
    def center(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def height(self) -> float:
        ...
    @height.setter
    def height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def width(self) -> float:
        ...
    @width.setter
    def width(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Superellipse:
    """
    Superelliptic distance E and its contour E = level (eq. superEllipticDist).
    """
    @staticmethod
    def around(rectangle: Rectangle, clearance: typing.SupportsFloat | typing.SupportsIndex) -> Superellipse:
        """
        The contour rule: E = 0 through the corners, level through the inflated corners.
        """
    def __init__(self, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], a: typing.SupportsFloat | typing.SupportsIndex, b: typing.SupportsFloat | typing.SupportsIndex, n: typing.SupportsFloat | typing.SupportsIndex, level: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def distance(self, points: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        E per row.
        """
    def gradient(self, points: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        """
        grad E per row.
        """
    def project(self, points: typing.Any) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.bool], "[m, 1]"]]:
        """
        Nearest contour points: (points, outward normals, tangents, inside).
        """
    def validate(self) -> None:
        ...
    @property
    def a(self) -> float:
        ...
    @a.setter
    def a(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def b(self) -> float:
        ...
    @b.setter
    def b(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @center.setter
    def center(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def level(self) -> float:
        ...
    @level.setter
    def level(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def n(self) -> float:
        ...
    @n.setter
    def n(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Circle:
    """
    A circle that may move, e.g. the attackers' connectivity region.
    """
    def __init__(self, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], radius: typing.SupportsFloat | typing.SupportsIndex, center_velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"] = ...) -> None:
        ...
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @center.setter
    def center(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def center_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @center_velocity.setter
    def center_velocity(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def radius(self) -> float:
        ...
    @radius.setter
    def radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class TrackingBound:
    """
    Theorem 1's constants and the bound b_d.
    """
    def __repr__(self) -> str:
        ...
    @property
    def P(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 2]"]:
        ...
    @property
    def bound(self) -> float:
        ...
    @property
    def c1(self) -> float:
        ...
    @property
    def c2(self) -> float:
        ...
    @property
    def c3(self) -> float:
        ...
    @property
    def c4(self) -> float:
        ...
class Integrator:
    """
    Time integration of r' = v, v' = u - C_d v with u held over a step.
    
    Members:
    
      rk4
    
      euler
    
      exact
    """
    __members__: typing.ClassVar[dict[str, Integrator]]
    euler: typing.ClassVar[Integrator]
    exact: typing.ClassVar[Integrator]
    rk4: typing.ClassVar[Integrator]
    @typing.overload
    def __eq__(self, other: Integrator) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Integrator) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class RecordOverflow:
    """
    What a recording does beyond simulation.record_budget.
    
    Members:
    
      decimate
    
      refuse
    """
    __members__: typing.ClassVar[dict[str, RecordOverflow]]
    decimate: typing.ClassVar[RecordOverflow]
    refuse: typing.ClassVar[RecordOverflow]
    @typing.overload
    def __eq__(self, other: RecordOverflow) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: RecordOverflow) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Phase:
    """
    The defenders' phase.
    
    Members:
    
      idle
    
      gathering
    
      formation
    
      herding
    """
    __members__: typing.ClassVar[dict[str, Phase]]
    formation: typing.ClassVar[Phase]
    gathering: typing.ClassVar[Phase]
    herding: typing.ClassVar[Phase]
    idle: typing.ClassVar[Phase]
    @typing.overload
    def __eq__(self, other: Phase) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Phase) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class SimulationParams:
    """
    Fixed-step time stepping.
    """
    fields: typing.ClassVar[tuple] = ('dt', 'duration', 'integrator', 'record_every', 'record_budget', 'record_overflow')
    def __copy__(self) -> SimulationParams:
        ...
    def __deepcopy__(self, memo: dict) -> SimulationParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def dt(self) -> float:
        """
        step [s]
        """
    @dt.setter
    def dt(self, arg1: typing.Any) -> None:
        ...
    @property
    def duration(self) -> float:
        """
        [s]
        """
    @duration.setter
    def duration(self, arg1: typing.Any) -> None:
        ...
    @property
    def integrator(self) -> Integrator:
        """
        rk4 (default), euler or exact
        """
    @integrator.setter
    def integrator(self, arg0: Integrator) -> None:
        ...
    @property
    def record_budget(self) -> float:
        """
        the most a recording may hold [MiB]
        """
    @record_budget.setter
    def record_budget(self, arg1: typing.Any) -> None:
        ...
    @property
    def record_every(self) -> int:
        """
        keep every k-th step
        """
    @record_every.setter
    def record_every(self, arg1: typing.Any) -> None:
        ...
    @property
    def record_overflow(self) -> RecordOverflow:
        """
        decimate (default) or refuse beyond the budget
        """
    @record_overflow.setter
    def record_overflow(self, arg0: RecordOverflow) -> None:
        ...
class TrackingRule:
    """
    Which b_d sizes the net when tracking_bound is not given.
    
    Members:
    
      peak
    
      theorem
    """
    __members__: typing.ClassVar[dict[str, TrackingRule]]
    peak: typing.ClassVar[TrackingRule]
    theorem: typing.ClassVar[TrackingRule]
    @typing.overload
    def __eq__(self, other: TrackingRule) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: TrackingRule) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class GatheringRoute:
    """
    How a defender goes to its gathering slot.
    
    Members:
    
      planned
    
      direct
    """
    __members__: typing.ClassVar[dict[str, GatheringRoute]]
    direct: typing.ClassVar[GatheringRoute]
    planned: typing.ClassVar[GatheringRoute]
    @typing.overload
    def __eq__(self, other: GatheringRoute) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: GatheringRoute) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class FormationRoute:
    """
    How the defenders go from the semicircle to the StringNet.
    
    Members:
    
      arcs
    
      direct
    """
    __members__: typing.ClassVar[dict[str, FormationRoute]]
    arcs: typing.ClassVar[FormationRoute]
    direct: typing.ClassVar[FormationRoute]
    @typing.overload
    def __eq__(self, other: FormationRoute) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: FormationRoute) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class FormationSplit:
    """
    Which way the semicircle closes into the polygon.
    
    Members:
    
      paper
    
      both_ends
    """
    __members__: typing.ClassVar[dict[str, FormationSplit]]
    both_ends: typing.ClassVar[FormationSplit]
    paper: typing.ClassVar[FormationSplit]
    @typing.overload
    def __eq__(self, other: FormationSplit) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: FormationSplit) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class HerdingRoute:
    """
    How the virtual agent takes the net to S.
    
    Members:
    
      planned
    
      direct
    """
    __members__: typing.ClassVar[dict[str, HerdingRoute]]
    direct: typing.ClassVar[HerdingRoute]
    planned: typing.ClassVar[HerdingRoute]
    @typing.overload
    def __eq__(self, other: HerdingRoute) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: HerdingRoute) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Teams:
    """
    How many nets: one team per sub-swarm, or the paper's one net.
    
    Members:
    
      per_swarm
    
      one
    """
    __members__: typing.ClassVar[dict[str, Teams]]
    one: typing.ClassVar[Teams]
    per_swarm: typing.ClassVar[Teams]
    @typing.overload
    def __eq__(self, other: Teams) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Teams) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class StrategyParams:
    """
    The defenders' plan; None: derived.
    """
    fields: typing.ClassVar[tuple] = ('rho_ac', 'tracking_bound', 'tracking_rule', 'rho_sn', 'rho_sn_max', 'rho_df_s', 'rho_df_g', 'd_ac_max', 'epsilon', 'b_close', 'replan_period', 'gathering_route', 'path_clearance', 'path_input', 'path_fillet', 'path_corner_cut', 'gathering_lead', 'gathering_step', 'formation_route', 'formation_split', 'herding_route', 'supervise', 'late_margin', 'stall_time', 'stall_distance', 'net_fit', 'face_p_share', 'teams', 'team_hold')
    def __copy__(self) -> StrategyParams:
        ...
    def __deepcopy__(self, memo: dict) -> StrategyParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def b_close(self) -> float:
        """
        in-place tolerance for strings and phases [m]
        """
    @b_close.setter
    def b_close(self, arg1: typing.Any) -> None:
        ...
    @property
    def d_ac_max(self) -> float | None:
        """
        ACoM travel during formation [m]
        """
    @d_ac_max.setter
    def d_ac_max(self, arg1: typing.Any) -> None:
        ...
    @property
    def epsilon(self) -> float | None:
        """
        formation starts when ||r_df^g - r_ac|| < epsilon [m]
        """
    @epsilon.setter
    def epsilon(self, arg1: typing.Any) -> None:
        ...
    @property
    def face_p_share(self) -> float:
        """
        herding: the polygon turns a string's middle toward P, its places at most this share of v_md (0: rigid) [-]
        """
    @face_p_share.setter
    def face_p_share(self, arg1: typing.Any) -> None:
        ...
    @property
    def formation_route(self) -> FormationRoute:
        """
        arcs (round the ACoM) or direct (straight at the places)
        """
    @formation_route.setter
    def formation_route(self, arg0: FormationRoute) -> None:
        ...
    @property
    def formation_split(self) -> FormationSplit:
        """
        paper (D_N goes round one side) or both_ends (D_1 and D_N meet behind)
        """
    @formation_split.setter
    def formation_split(self, arg0: FormationSplit) -> None:
        ...
    @property
    def gathering_lead(self) -> float:
        """
        the defenders in place this long before the attackers [s]
        """
    @gathering_lead.setter
    def gathering_lead(self, arg1: typing.Any) -> None:
        ...
    @property
    def gathering_route(self) -> GatheringRoute:
        """
        planned (paths around the obstacles) or direct
        """
    @gathering_route.setter
    def gathering_route(self, arg0: GatheringRoute) -> None:
        ...
    @property
    def gathering_step(self) -> float:
        """
        between candidate gathering formations along the path [m]
        """
    @gathering_step.setter
    def gathering_step(self, arg1: typing.Any) -> None:
        ...
    @property
    def herding_route(self) -> HerdingRoute:
        """
        planned (a route around the obstacles) or direct (the paper's law)
        """
    @herding_route.setter
    def herding_route(self, arg0: HerdingRoute) -> None:
        ...
    @property
    def late_margin(self) -> float:
        """
        a defender or the closing net this late is replanned for [s]
        """
    @late_margin.setter
    def late_margin(self, arg1: typing.Any) -> None:
        ...
    @property
    def net_fit(self) -> bool:
        """
        shift and turn the closed net's polygon off a place an obstacle blocks (off: round the ACoM)
        """
    @net_fit.setter
    def net_fit(self, arg0: bool) -> None:
        ...
    @property
    def path_clearance(self) -> float:
        """
        planned paths' margin beyond the obstacle's R_hat [m]
        """
    @path_clearance.setter
    def path_clearance(self, arg1: typing.Any) -> None:
        ...
    @property
    def path_corner_cut(self) -> float:
        """
        largest distance of a corner arc from its corner [m]
        """
    @path_corner_cut.setter
    def path_corner_cut(self, arg1: typing.Any) -> None:
        ...
    @property
    def path_fillet(self) -> float:
        """
        largest corner arc of a planned path [m]
        """
    @path_fillet.setter
    def path_fillet(self, arg1: typing.Any) -> None:
        ...
    @property
    def path_input(self) -> float:
        """
        the share of u_md a planned path's reference asks [-]
        """
    @path_input.setter
    def path_input(self, arg1: typing.Any) -> None:
        ...
    @property
    def replan_period(self) -> float:
        """
        re-planning period of the expected path while gathering [s]
        """
    @replan_period.setter
    def replan_period(self, arg1: typing.Any) -> None:
        ...
    @property
    def rho_ac(self) -> float | None:
        """
        attackers' connectivity radius [m]
        """
    @rho_ac.setter
    def rho_ac(self, arg1: typing.Any) -> None:
        ...
    @property
    def rho_df_g(self) -> float | None:
        """
        gathering center's distance from r_p [m]
        """
    @rho_df_g.setter
    def rho_df_g(self, arg1: typing.Any) -> None:
        ...
    @property
    def rho_df_s(self) -> float | None:
        """
        gathering semicircle radius [m]
        """
    @rho_df_s.setter
    def rho_df_s(self, arg1: typing.Any) -> None:
        ...
    @property
    def rho_sn(self) -> float | None:
        """
        StringNet radius [m]
        """
    @rho_sn.setter
    def rho_sn(self, arg1: typing.Any) -> None:
        ...
    @property
    def rho_sn_max(self) -> float | None:
        """
        largest formation footprint that passes [m]
        """
    @rho_sn_max.setter
    def rho_sn_max(self, arg1: typing.Any) -> None:
        ...
    @property
    def stall_distance(self) -> float:
        """
        ... by this much [m]
        """
    @stall_distance.setter
    def stall_distance(self, arg1: typing.Any) -> None:
        ...
    @property
    def stall_time(self) -> float:
        """
        a swarm or net that comes no nearer for this long has stalled [s]
        """
    @stall_time.setter
    def stall_time(self, arg1: typing.Any) -> None:
        ...
    @property
    def supervise(self) -> bool:
        """
        watch every phase against its prediction and re-plan (off: the paper's phases)
        """
    @supervise.setter
    def supervise(self, arg0: bool) -> None:
        ...
    @property
    def team_hold(self) -> float:
        """
        the new swarms stand this long before the teams change [s]
        """
    @team_hold.setter
    def team_hold(self, arg1: typing.Any) -> None:
        ...
    @property
    def teams(self) -> Teams:
        """
        per_swarm (a swarm that splits is taken by one team per part) or one (the paper's one net)
        """
    @teams.setter
    def teams(self, arg0: Teams) -> None:
        ...
    @property
    def tracking_bound(self) -> float | None:
        """
        b_d [m]; None: by tracking_rule
        """
    @tracking_bound.setter
    def tracking_bound(self, arg1: typing.Any) -> None:
        ...
    @property
    def tracking_rule(self) -> TrackingRule:
        """
        peak (default: the error dynamics' worst case) or theorem
        """
    @tracking_rule.setter
    def tracking_rule(self, arg0: TrackingRule) -> None:
        ...
class StringModel:
    """
    What a closed string is to the attackers.
    
    Members:
    
      barrier
    
      sensed
    """
    __members__: typing.ClassVar[dict[str, StringModel]]
    barrier: typing.ClassVar[StringModel]
    sensed: typing.ClassVar[StringModel]
    @typing.overload
    def __eq__(self, other: StringModel) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: StringModel) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class StringsParams:
    """
    The strings: physical barriers (default) or sensed boundaries.
    """
    fields: typing.ClassVar[tuple] = ('model')
    def __copy__(self) -> StringsParams:
        ...
    def __deepcopy__(self, memo: dict) -> StringsParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def model(self) -> StringModel:
        """
        barrier (an attacker stops at a string) or sensed (crossing is an escape)
        """
    @model.setter
    def model(self, arg0: StringModel) -> None:
        ...
class SafetyParams:
    """
    The safety filter on the defenders' inputs (control barrier functions).
    """
    fields: typing.ClassVar[tuple] = ('filter', 'rate', 'margin', 'attacker_margin', 'herding_margin', 'braking', 'sensing_radius', 'push_rate', 'foreign_clearance')
    def __copy__(self) -> SafetyParams:
        ...
    def __deepcopy__(self, memo: dict) -> SafetyParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def attacker_margin(self) -> float:
        """
        beyond the attackers' R_hat [m]
        """
    @attacker_margin.setter
    def attacker_margin(self, arg1: typing.Any) -> None:
        ...
    @property
    def braking(self) -> float:
        """
        the share of u_md the barriers count on for braking [-]
        """
    @braking.setter
    def braking(self, arg1: typing.Any) -> None:
        ...
    @property
    def filter(self) -> bool:
        """
        on (default) or off: the paper's law alone
        """
    @filter.setter
    def filter(self, arg0: bool) -> None:
        ...
    @property
    def foreign_clearance(self) -> float:
        """
        with several teams, a defender keeps this far from another team's attackers [m]
        """
    @foreign_clearance.setter
    def foreign_clearance(self, arg1: typing.Any) -> None:
        ...
    @property
    def herding_margin(self) -> float:
        """
        beyond the attackers' R_hat while herding (their measured acceleration kept) [m]
        """
    @herding_margin.setter
    def herding_margin(self, arg1: typing.Any) -> None:
        ...
    @property
    def margin(self) -> float:
        """
        beyond the obstacles' and the other defenders' R_hat [m]
        """
    @margin.setter
    def margin(self, arg1: typing.Any) -> None:
        ...
    @property
    def push_rate(self) -> float:
        """
        a defender moves toward the obstacle an attacker near it is gap from at most this rate x gap (0: off) [1/s]
        """
    @push_rate.setter
    def push_rate(self, arg1: typing.Any) -> None:
        ...
    @property
    def rate(self) -> float:
        """
        alpha of h' >= -alpha h [1/s]
        """
    @rate.setter
    def rate(self, arg1: typing.Any) -> None:
        ...
    @property
    def sensing_radius(self) -> float:
        """
        each defender's own sensing of the attackers near it, for its barriers [m]
        """
    @sensing_radius.setter
    def sensing_radius(self, arg1: typing.Any) -> None:
        ...
class SwarmsParams:
    """
    How the attackers' sub-swarms are found (DBSCAN) and tracked.
    """
    fields: typing.ClassVar[tuple] = ('eps', 'min_points', 'velocity_horizon', 'period', 'check_period')
    def __copy__(self) -> SwarmsParams:
        ...
    def __deepcopy__(self, memo: dict) -> SwarmsParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def check_period(self) -> float:
        """
        each swarm's radius is checked against its limit this often [s]
        """
    @check_period.setter
    def check_period(self, arg1: typing.Any) -> None:
        ...
    @property
    def eps(self) -> float | None:
        """
        DBSCAN's neighbourhood in the weighted state distance; not given: attackers.neighbor_radius [m]
        """
    @eps.setter
    def eps(self, arg1: typing.Any) -> None:
        ...
    @property
    def min_points(self) -> int:
        """
        a swarm has at least this many attackers (fewer: unclustered)
        """
    @min_points.setter
    def min_points(self, arg1: typing.Any) -> None:
        ...
    @property
    def period(self) -> float:
        """
        DBSCAN runs at least this often [s]
        """
    @period.setter
    def period(self, arg1: typing.Any) -> None:
        ...
    @property
    def velocity_horizon(self) -> float:
        """
        a velocity difference counts as the gap it opens in this time [s]
        """
    @velocity_horizon.setter
    def velocity_horizon(self, arg1: typing.Any) -> None:
        ...
class SensingParams:
    """
    Gaussian errors on the attacker states the defenders sense.
    """
    fields: typing.ClassVar[tuple] = ('position_noise', 'velocity_noise', 'seed')
    def __copy__(self) -> SensingParams:
        ...
    def __deepcopy__(self, memo: dict) -> SensingParams:
        ...
    def __init__(self, **kwargs) -> None:
        """
        Keyword construction: every field has a documented default; unknown names are a TypeError and the result is validated (ValueError naming the field and the rule).
        """
    def __repr__(self) -> str:
        ...
    def as_dict(self) -> dict:
        """
        The fields as a (nested) dict of plain Python values.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first field that breaks its rule.
        """
    @property
    def position_noise(self) -> float:
        """
        standard deviation [m]
        """
    @position_noise.setter
    def position_noise(self, arg1: typing.Any) -> None:
        ...
    @property
    def seed(self) -> int:
        """
        the noise generator's seed
        """
    @seed.setter
    def seed(self, arg1: typing.Any) -> None:
        ...
    @property
    def velocity_noise(self) -> float:
        """
        standard deviation [m/s]
        """
    @velocity_noise.setter
    def velocity_noise(self, arg1: typing.Any) -> None:
        ...
class Disc:
    """
    A disc: the protected or the safe area.
    """
    def __init__(self, center: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], radius: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @center.setter
    def center(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def radius(self) -> float:
        ...
    @radius.setter
    def radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Scenario:
    """
    A defence scenario (built by stringnet.load_scenario).
    """
    params: StringNetParams
    protected_area: Disc
    safe_area: Disc
    safety: SafetyParams
    sensing: SensingParams
    simulation: SimulationParams
    strategy: StrategyParams
    strings: StringsParams
    swarms: SwarmsParams
    def __copy__(self) -> Scenario:
        ...
    def __deepcopy__(self, memo: dict) -> Scenario:
        ...
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        ValueError naming the scenario key and the rule.
        """
    @property
    def attacker_positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        ...
    @attacker_positions.setter
    def attacker_positions(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 2]"]) -> None:
        ...
    @property
    def attacker_velocities(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        ...
    @attacker_velocities.setter
    def attacker_velocities(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 2]"]) -> None:
        ...
    @property
    def defender_positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        ...
    @defender_positions.setter
    def defender_positions(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 2]"]) -> None:
        ...
    @property
    def defender_velocities(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        ...
    @defender_velocities.setter
    def defender_velocities(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 2]"]) -> None:
        ...
    @property
    def extra_safe_areas(self) -> list[Disc]:
        ...
    @extra_safe_areas.setter
    def extra_safe_areas(self, arg0: collections.abc.Sequence[Disc]) -> None:
        ...
    @property
    def obstacles(self) -> list[Rectangle]:
        ...
    @obstacles.setter
    def obstacles(self, arg0: collections.abc.Sequence[Rectangle]) -> None:
        ...
    @property
    def sensing_radius(self) -> float:
        ...
    @sensing_radius.setter
    def sensing_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Derived:
    """
    The plan's quantities in use, given or derived.
    """
    def as_dict(self) -> dict:
        ...
    @property
    def b_close(self) -> float:
        ...
    @property
    def b_d(self) -> float:
        ...
    @property
    def b_d_peak(self) -> float:
        ...
    @property
    def b_d_theorem(self) -> float:
        ...
    @property
    def d_ac_max(self) -> float:
        ...
    @property
    def epsilon(self) -> float:
        ...
    @property
    def herd_clearance(self) -> float:
        ...
    @property
    def n_d_min(self) -> int:
        ...
    @property
    def rho_ac(self) -> float:
        ...
    @property
    def rho_bar(self) -> float:
        ...
    @property
    def rho_df_g(self) -> float:
        ...
    @property
    def rho_df_s(self) -> float:
        ...
    @property
    def rho_sn(self) -> float:
        ...
    @property
    def rho_sn_max(self) -> float:
        ...
    @property
    def u_md_h(self) -> float:
        ...
    @property
    def v_ma(self) -> float:
        ...
    @property
    def v_md(self) -> float:
        ...
class TeamPlan:
    """
    Which defenders take which swarm (assign_teams).
    """
    def __repr__(self) -> str:
        ...
    @property
    def cost(self) -> float:
        """
        the teams' total travel
        """
    @property
    def left(self) -> list[int]:
        """
        the swarms left for want of defenders, in priority order
        """
    @property
    def left_why(self) -> list[str]:
        """
        one line per left swarm
        """
    @property
    def served(self) -> list[int]:
        """
        the swarms given a team, in priority order
        """
    @property
    def team_of(self) -> list[int]:
        """
        per defender, the swarm it joins (-1: none)
        """
class LineSplit:
    """
    An open line cut into consecutive pieces, one per child swarm (split_line).
    """
    def __repr__(self) -> str:
        ...
    @property
    def cost(self) -> float:
        """
        the summed distance of each defender to its child's centre
        """
    @property
    def exact(self) -> bool:
        """
        every order of the children was tried
        """
    @property
    def order(self) -> list[int]:
        """
        the children along the line, first to last
        """
    @property
    def team_of(self) -> list[int]:
        """
        per defender in line order, the child it joins
        """
class Simulator:
    """
    Step-by-step access to the closed loop.
    """
    def __init__(self, scenario: Scenario) -> None:
        ...
    def set_attackers(self, r: typing.Any, v: typing.Any) -> None:
        """
        Replace the attackers' states (measured ones) before the next step.
        """
    def set_defenders(self, r: typing.Any, v: typing.Any) -> None:
        """
        Replace the defenders' states (measured ones) before the next step.
        """
    def step(self) -> bool:
        """
        One step; False once the run has ended.
        """
    def summary(self) -> dict:
        """
        The run so far, as stringnet run reports it.
        """
    @property
    def acom(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    @property
    def attacker_controls(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        ...
    @property
    def attacker_positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        ...
    @property
    def attacker_velocities(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        ...
    @property
    def defender_controls(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        ...
    @property
    def defender_positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        ...
    @property
    def defender_teams(self) -> list[int]:
        """
        Each defender's team (0: the one net; -1: in no team)
        """
    @property
    def defender_velocities(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
        ...
    @property
    def derived(self) -> Derived:
        ...
    @property
    def formation_center(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        The StringNet formation's centre: the ACoM, held where the net clears P
        """
    @property
    def outcome(self) -> str:
        ...
    @property
    def phase(self) -> Phase:
        ...
    @property
    def ratios(self) -> typing.Annotated[list[float], "FixedSize(6)"]:
        ...
    @property
    def reason(self) -> str:
        ...
    @property
    def roles(self) -> list[int]:
        ...
    @property
    def string_pairs(self) -> list[tuple[int, int]]:
        """
        Every string of every net as (defender, defender)
        """
    @property
    def strings(self) -> list[bool]:
        """
        The one net's strings in role order (all False once teams took over)
        """
    @property
    def teams_active(self) -> bool:
        """
        True once the swarm split and one team per swarm took over from the one net
        """
    @property
    def time(self) -> float:
        ...
def _buffer_address(points: typing.Any) -> int:
    """
    Address of the data the core sees for an (N, 2) argument (tests that no copy was made).
    """
def assign_teams(travel: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], needed: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], priority: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> TeamPlan:
    """
    Teams for the swarms: served in priority order while their needs fit, every defender used, each served swarm k given at least needed[k], the total travel(j, k) least (exact).
    """
def blend(doublet: Doublet, delta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    sigma(delta) of eq. (1), elementwise.
    """
def blend_coefficients(doublet: Doublet) -> typing.Annotated[list[float], "FixedSize(4)"]:
    """
    (A, B, C, D) of eq. (1).
    """
def blend_derivative(doublet: Doublet, delta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    d sigma / d delta, elementwise.
    """
def blended_avoidance(potential: Potential, blend: Doublet, delta: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], r_i: typing.Any, v_i: typing.Any, r_j: typing.Any, v_j: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
    """
    sigma(delta) u_p(x_i^j) per row; the potential is not evaluated where sigma = 0.
    """
def broken_assumptions(scenario: Scenario, derived: Derived) -> list[str]:
    """
    Every assumption of the paper that the scenario breaks, one sentence each.
    """
def circle_agents(circle: Circle, positions: typing.Any, velocities: typing.Any) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]]:
    """
    delta-agents on a circle: (positions, velocities).
    """
def cluster_attackers(r: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 2]"], v: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 2]"], eps: typing.SupportsFloat | typing.SupportsIndex, min_points: typing.SupportsInt | typing.SupportsIndex = 3, velocity_horizon: typing.SupportsFloat | typing.SupportsIndex = 0.5) -> list[int]:
    """
    DBSCAN of the attackers over the state distance sqrt(|dr|^2 + velocity_horizon^2 |dv|^2): a label per attacker, 0, 1, ... numbered by each cluster's lowest member, -1 unclustered (noise, or a cluster left below min_points when earlier clusters took its border points). The referee's clustering (swarms.hpp).
    """
def contour_agents(superellipse: Superellipse, positions: typing.Any, velocities: typing.Any) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]]:
    """
    beta/delta-agents on the contour: (positions, velocities (v . t) t).
    """
def crosses_string(attacker_start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], attacker_end: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], end0_start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], end0_end: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], end1_start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], end1_end: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> bool:
    """
    Does the attacker's center cross the string while all three points move linearly over the step?
    """
def defenders_needed(derived: ...) -> int:
    """
    The defenders a swarm's net needs: N_d^min (three at least) where a net fits, else the tightest net's sides holding rho_ac.
    """
def derive(scenario: Scenario) -> Derived:
    """
    The plan's quantities (given or by the documented rules); ValueError for an invalid scenario.
    """
def given_up(scenario: Scenario, derived: Derived) -> list[str]:
    """
    Which guarantee of the paper each rule that stands in for a broken inequality gives up, one sentence each.
    """
@typing.overload
def herding_overshoot(max_accel_herd: typing.SupportsFloat | typing.SupportsIndex, drag: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    rho_bar = u_md^h (1 - ln 2) / C_d^2 (the linear drag).
    """
@typing.overload
def herding_overshoot(max_accel_herd: typing.SupportsFloat | typing.SupportsIndex, environment: EnvironmentParams) -> float:
    """
    rho_bar for the environment's drag: u_md^h (1 - ln 2) / C_d^2 (linear) or ln 2 / (2 C_d) (quadratic).
    """
def integrate(method: Integrator, drag: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex, r: typing.Any, v: typing.Any, u: typing.Any, drag_model: DragModel = ...) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]]:
    """
    One step of r' = v, v' = u - F(v) with u held: (r, v) after dt; F = C_d v (linear) or C_d |v| v.
    """
def min_cost_assignment(cost: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> list[int]:
    """
    Column for each row of a square cost matrix, least total.
    """
def minimum_defenders(rho_ac: typing.SupportsFloat | typing.SupportsIndex, b_d: typing.SupportsFloat | typing.SupportsIndex, rho_sn_max: typing.SupportsFloat | typing.SupportsIndex) -> int:
    """
    N_d^min of the StringNet formation section.
    """
def net_defenders(rho_sn: typing.SupportsFloat | typing.SupportsIndex, rho_ac: typing.SupportsFloat | typing.SupportsIndex, b_d: typing.SupportsFloat | typing.SupportsIndex, most: typing.SupportsInt | typing.SupportsIndex = 64) -> int:
    """
    The fewest sides n >= 3 whose polygon of radius rho_sn holds rho_ac + b_d in its inscribed circle (a team's size).
    """
def peak_tracking_error(k_position: typing.SupportsFloat | typing.SupportsIndex, k_velocity: typing.SupportsFloat | typing.SupportsIndex, disturbance: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    The practical b_d: disturbance times the integral of |h|, h the error's impulse response.
    """
def potential_control(potential: Potential, r_i: typing.Any, v_i: typing.Any, r_j: typing.Any, v_j: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
    """
    u_p = -zeta (v_i - v_j) - mu grad V per row.
    """
def potential_derivative(potential: Potential, R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    dV/dR, elementwise.
    """
def potential_gradient(potential: Potential, r_i: typing.Any, r_j: typing.Any) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
    """
    grad_{r_i} V(||r_i - r_j||) per row.
    """
def potential_value(potential: Potential, R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    V(R), elementwise; ValueError at or inside R_hat.
    """
def run(scenario: Scenario, record: bool = True) -> tuple[dict, typing.Any]:
    """
    Run the closed loop: (summary dict, dict of arrays or None). The GIL is released while it runs.
    """
def run_batch(scenarios: collections.abc.Sequence[Scenario], threads: typing.SupportsInt | typing.SupportsIndex = 1) -> list:
    """
    Run many scenarios in one call on `threads` threads with the GIL released; a run that raises gives {'outcome': None, 'error': message}.
    """
def safe_area_holds_net(scenario: Scenario, derived: Derived) -> bool:
    """
    Can S hold the closed net with b_d to spare? Else the run's goal is contained.
    """
def saturate(u: typing.Any, u_max: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
    """
    min(u_max, ||u||) u / ||u|| per row; 0 at u = 0.
    """
def shortest_path(start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], goal: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"], obstacles: collections.abc.Sequence[Rectangle], margin: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
    """
    Shortest path around the rectangles grown by margin, (K, 2); ValueError when the goal cannot be reached.
    """
def sig(x: typing.Any, alpha: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"]:
    """
    sig^alpha(x) = x ||x||^(alpha-1) per row; 0 at x = 0.
    """
def solve_lyapunov(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], Q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    P with A^T P + P A = -Q.
    """
def split_line(line: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 2]"], centres: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 2]"], needed: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], exact_limit: typing.SupportsInt | typing.SupportsIndex = 6) -> LineSplit:
    """
    Cut a team's open line into consecutive pieces, child c's of at least needed[c] defenders, least summed distance to the children's centres (exact up to exact_limit children, else in the centres' order along the line).
    """
def string_agents(end0_positions: typing.Any, end0_velocities: typing.Any, end1_positions: typing.Any, end1_velocities: typing.Any, points: typing.Any) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
    """
    Projection of each point on its string: (positions, velocities, t).
    """
def tracking_error_bound(k_position: typing.SupportsFloat | typing.SupportsIndex, k_velocity: typing.SupportsFloat | typing.SupportsIndex, disturbance: typing.SupportsFloat | typing.SupportsIndex, c0: typing.SupportsFloat | typing.SupportsIndex, Q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 2]"] = ...) -> TrackingBound:
    """
    Theorem 1: b_d = (c4/c3) sqrt(c2/c1) disturbance / c0.
    """
EXACT_SPLIT_CHILDREN: int = 6
