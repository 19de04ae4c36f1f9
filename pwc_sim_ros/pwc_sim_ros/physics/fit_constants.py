"""Re-derive the calibrated plant constants against Tables 4 and 5 (scipy least squares).

    python -m pwc_sim_ros.physics.fit_constants [--quick] [--yaw-only]

Free parameters (the ones the thesis left loose): surge_drag_coefficient d_u (eq. 53), the jet velocity
v_2 of the throttle map at 11/22/32 % (eq. 56), jet_thrust_gain (eq. 55), yaw_damping_per_speed,
yaw_damping_linear and yaw_damping_quadratic (eq. 54 + speed-scaled term), all in SI (d_u = -c_u rho/2 a and
N_r|r| = -c_psi rho/2 of Table 3's c's at its rho 1.0025, craft_parameters.py).  Everything else is fixed at
the thesis values.  The shipped yaw constants come from ``--yaw-only`` (N_rU, N_r0, N_r|r| free;
the surge and jet constants held): with the SI added mass, the jet steering by momentum and the
cross-flow drag (craft_parameters.py) the yaw constants alone meet Table 4, so the surge constants,
and with them the coast the leash's stopping model rests on, stay as Table 5 fitted them
(docs/plant.md, "Calibration result").  The residuals are the identification experiments of identification.py
run on the plant (ideal actuators), each divided by its tolerance (5 % steady speed,
20 % surge time constant, 10 % Nomoto K, 25 % Nomoto T), so the optimum is the one that
best centres every target inside its band.  Prints the fitted values next to the ones
shipped in craft_parameters.py and the target/achieved table.
"""
from __future__ import annotations

import argparse
import json
import math

import numpy as np
from scipy.optimize import least_squares

from pwc_sim_ros.physics.craft_parameters import CraftParameters
from pwc_sim_ros.physics.identification import NOMOTO_TARGETS, SURGE_TARGETS, identify_nomoto, identify_surge

FREE = ('surge_drag_coefficient', 'jet_v2_011', 'jet_v2_022', 'jet_v2_032', 'jet_thrust_gain',
        'yaw_damping_per_speed', 'yaw_damping_linear', 'yaw_damping_quadratic')
# d_u [kg/m] in [7.5, 750] and N_r|r| [N m s^2/rad^2] in [0, 1000]: Table 3's c_u in [-5000, -50] and c_psi in
# [-2000, 0] at its rho 1.0025 (a = 0.3 m); N_r0 >= 1: some linear yaw damping at rest
LOWER = (7.5, 2.6, 4.1, 6.1, 0.5, 0.0, 1.0, 0.0)
UPPER = (750.0, 40.0, 50.0, 60.0, 200.0, 1000.0, 500.0, 1000.0)
KNOT_THROTTLES = (0.11, 0.22, 0.32)


def get_free(craft: CraftParameters):
    knots = dict(craft.jet_velocity_knots)
    return [craft.surge_drag_coefficient, knots[0.11], knots[0.22], knots[0.32], craft.jet_thrust_gain,
            craft.yaw_damping_per_speed, craft.yaw_damping_linear, craft.yaw_damping_quadratic]
TOL_SPEED, TOL_TD, TOL_K, TOL_T = 0.05, 0.20, 0.10, 0.25


def craft_from(x, base: CraftParameters) -> CraftParameters:
    x = [float(v) for v in x]
    return base.with_(surge_drag_coefficient=x[0], jet_velocity_knots=tuple(zip(KNOT_THROTTLES, x[1:4])),
                      jet_thrust_gain=x[4], yaw_damping_per_speed=x[5], yaw_damping_linear=x[6],
                      yaw_damping_quadratic=x[7])


def evaluate(craft: CraftParameters, both_signs: bool = False) -> dict:
    """All identification results of the calibration experiments."""
    rows = []
    for thr, u_target, td_target in SURGE_TARGETS:
        fit = identify_surge(craft, thr)
        rows.append(dict(test='surge', input=thr, quantity='u_ss', target=u_target, achieved=fit.steady_state))
        rows.append(dict(test='surge', input=thr, quantity='T_d', target=td_target, achieved=fit.time_constant))
    for speed, k_target, t_target in NOMOTO_TARGETS:
        k, t = identify_nomoto(craft, speed, both_signs=both_signs)
        rows.append(dict(test='nomoto', input=speed, quantity='K', target=k_target, achieved=k))
        rows.append(dict(test='nomoto', input=speed, quantity='T', target=t_target, achieved=t))
    for row in rows:
        row['error'] = row['achieved'] / row['target'] - 1.0
    return rows


_TOL = dict(u_ss=TOL_SPEED, T_d=TOL_TD, K=TOL_K, T=TOL_T)


def residuals(x, base):
    try:
        rows = evaluate(craft_from(x, base))
    except (ValueError, FloatingPointError, OverflowError):
        return np.full(12, 1e3)
    res = np.array([r['error'] / _TOL[r['quantity']] for r in rows])
    return np.where(np.isfinite(res), res, 1e3)


YAW_ONLY = (5, 6, 7)     # indices of FREE: yaw_damping_per_speed, yaw_damping_linear, yaw_damping_quadratic


def fit(base: CraftParameters, x0=None, max_nfev: int = 200, free=None):
    """Least squares over FREE (or the indices ``free`` of it, the others held at ``x0``/``base``)."""
    x0 = np.array(get_free(base) if x0 is None else x0, dtype=float)
    x0 = np.clip(x0, np.array(LOWER) + 1e-9, np.array(UPPER) - 1e-9)
    idx = list(range(len(FREE))) if free is None else list(free)

    def res(y):
        x = x0.copy()
        x[idx] = y
        return residuals(x, base)

    y0 = x0[idx]
    sol = least_squares(res, y0, bounds=(np.array(LOWER)[idx], np.array(UPPER)[idx]), diff_step=1e-3,
                        x_scale=np.maximum(np.abs(y0), 1.0), max_nfev=max_nfev, xtol=1e-12, ftol=1e-10)
    x = x0.copy()
    x[idx] = sol.x
    sol.x = x
    return sol


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--quick', action='store_true', help='evaluate the shipped constants only, no optimisation')
    ap.add_argument('--from-thesis', action='store_true', help='start from the thesis Table 3 constants')
    ap.add_argument('--max-nfev', type=int, default=200)
    ap.add_argument('--yaw-only', action='store_true',
                    help='fit only the yaw constants (N_rU, N_r0, N_r|r|), surge and jet held: how the shipped set was found')
    args = ap.parse_args(argv)
    shipped = CraftParameters()
    if not args.quick:
        start = CraftParameters.thesis_table3() if args.from_thesis else shipped
        x0 = None
        if args.from_thesis:   # thesis damping, sqrt throttle map of eq. 56 with p_1 = p_2 (1 + 9 u)
            v9 = [math.sqrt(2 * start.ambient_pressure * 9.0 * t / start.rho) for t in KNOT_THROTTLES]
            x0 = [start.surge_drag_coefficient] + v9 + [start.jet_thrust_gain, 50.0, 0.0, start.yaw_damping_quadratic]
        sol = fit(start, x0, args.max_nfev, YAW_ONLY if args.yaw_only else None)
        fitted = craft_from(sol.x, shipped)
        print('# fitted (least squares, cost %.4g, %d evaluations, %s)' % (sol.cost, sol.nfev, sol.message))
        print('%-26s %14s %14s' % ('parameter', 'fitted', 'shipped'))
        for k, a, b in zip(FREE, get_free(fitted), get_free(shipped)):
            print('%-26s %14.5g %14.5g' % (k, a, b))
    else:
        fitted = shipped
    print('\n# calibration table of the SHIPPED constants (both steer signs averaged)')
    rows = evaluate(shipped, both_signs=True)
    print('%-7s %6s %-5s %8s %9s %8s %6s' % ('test', 'input', 'qty', 'target', 'achieved', 'error', 'tol'))
    for r in rows:
        print('%-7s %6.2f %-5s %8.3f %9.3f %+7.1f%% %5.0f%%' % (
            r['test'], r['input'], r['quantity'], r['target'], r['achieved'], 100 * r['error'],
            100 * _TOL[r['quantity']]))
    if not args.quick:
        print('\n# same table for the FITTED constants')
        for r in evaluate(fitted, both_signs=True):
            print('%-7s %6.2f %-5s %8.3f %9.3f %+7.1f%%' % (
                r['test'], r['input'], r['quantity'], r['target'], r['achieved'], 100 * r['error']))
        print(json.dumps(dict(zip(FREE, get_free(fitted)))))


if __name__ == '__main__':
    main()
