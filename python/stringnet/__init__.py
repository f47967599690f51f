"""StringNet herding of an adversarial swarm (Chipade & Panagou, CDC 2019).

The mathematics runs in a compiled Eigen core (``stringnet._core``); this package
re-exports it under the same names as in C++. Per-agent arrays are ``(N, 2)``:
a C-contiguous float64 array is read in place, other real array-likes are
converted, and any other shape raises ``TypeError``. Bad parameters raise
``ValueError`` (``ParameterError``) naming the field and the rule.
"""

from ._core import (
    Circle,
    DefenderParams,
    Doublet,
    EnvironmentParams,
    FiniteTimeParams,
    FlockingParams,
    FormationParams,
    HerdingParams,
    ObstacleAvoidance,
    PairAvoidance,
    ParameterError,
    Potential,
    Rectangle,
    StringNetParams,
    Superellipse,
    TrackingBound,
    blend,
    blend_coefficients,
    blend_derivative,
    blended_avoidance,
    circle_agents,
    contour_agents,
    herding_overshoot,
    minimum_defenders,
    potential_control,
    potential_derivative,
    potential_gradient,
    potential_value,
    saturate,
    sig,
    solve_lyapunov,
    string_agents,
    tracking_error_bound,
)

__version__ = "0.1.0"

__all__ = [
    "Circle",
    "DefenderParams",
    "Doublet",
    "EnvironmentParams",
    "FiniteTimeParams",
    "FlockingParams",
    "FormationParams",
    "HerdingParams",
    "ObstacleAvoidance",
    "PairAvoidance",
    "ParameterError",
    "Potential",
    "Rectangle",
    "StringNetParams",
    "Superellipse",
    "TrackingBound",
    "blend",
    "blend_coefficients",
    "blend_derivative",
    "blended_avoidance",
    "circle_agents",
    "contour_agents",
    "herding_overshoot",
    "minimum_defenders",
    "potential_control",
    "potential_derivative",
    "potential_gradient",
    "potential_value",
    "saturate",
    "sig",
    "solve_lyapunov",
    "string_agents",
    "tracking_error_bound",
]
