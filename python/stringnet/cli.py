"""The ``stringnet`` command line."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from . import StringNetParams, herding_overshoot, minimum_defenders, tracking_error_bound

# Example geometry for `stringnet bounds` until scenarios derive it: the attackers'
# connectivity radius of REFERENCE_VALUES.md and a 300 m formation footprint.
DEFAULT_RHO_AC = 54.0
DEFAULT_RHO_SN_MAX = 300.0


def _bounds(args: argparse.Namespace) -> int:
    params = StringNetParams()
    params.validate()
    formation = params.formation
    disturbance = formation.disturbance(params.attackers.max_accel)
    tb = tracking_error_bound(formation.k_sn_position, formation.k_sn_velocity, disturbance, formation.c0)
    print("Theorem 1 (StringNet formation, default parameters):")
    print(f"  gains k_sn_position = {formation.k_sn_position:g} 1/s^2, k_sn_velocity = {formation.k_sn_velocity:g} 1/s")
    print(f"  disturbance bound ||v_ac'|| <= 2 u_ma = {disturbance:g} m/s^2, c0 = {formation.c0:g}, Q = I")
    print(f"  P = {np.round(tb.P, 6).tolist()}")
    print(f"  c1 = {tb.c1:.6f}, c2 = {tb.c2:.6f}, c3 = {tb.c3:.6f}, c4 = {tb.c4:.6f}")
    print(f"  b_d = {tb.bound:.4f} m")
    b_d = tb.bound if args.b_d is None else args.b_d
    source = "Theorem 1" if args.b_d is None else "--b-d"
    n_min = minimum_defenders(args.rho_ac, b_d, args.rho_sn_max)
    print(f"N_d^min = {n_min} for rho_ac = {args.rho_ac:g} m, rho_sn_max = {args.rho_sn_max:g} m, b_d = {b_d:.4f} m ({source})")
    rho_bar = herding_overshoot(params.herding.max_accel_herd, params.environment.drag)
    print(f"rho_bar = {rho_bar:.4f} m (Theorem 2, u_md^h = {params.herding.max_accel_herd:g} m/s^2, C_d = {params.environment.drag:g} 1/s)")
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="stringnet", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    bounds = sub.add_parser("bounds", help="print Theorem 1's b_d and N_d^min for the default parameters")
    bounds.add_argument("--rho-ac", type=float, default=DEFAULT_RHO_AC, help="attackers' connectivity radius [m]")
    bounds.add_argument("--rho-sn-max", type=float, default=DEFAULT_RHO_SN_MAX, help="largest formation footprint that passes [m]")
    bounds.add_argument("--b-d", type=float, default=None, help="use this tracking bound for N_d^min instead of Theorem 1's [m]")
    bounds.set_defaults(run=_bounds)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return args.run(args)
    except ValueError as exc:  # bad input: one line, exit status 2
        print(f"stringnet {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
