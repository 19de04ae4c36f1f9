"""What the SI heave and pitch option does (``CraftParameters(heave_pitch_added_mass=STRIP_THEORY)``).

``python -m pwc_sim_ros.evaluation.heave_pitch_si [--quick]`` prints, for the default plant (EQ48) and the
option (STRIP_THEORY) side by side (docs/plant.md, "SI heave and pitch as an option"):

* calm water: the heave and pitch modes of the plant linearised about its straight run at 0, 2, 5, 6 and
  8 m/s (central-difference Jacobian of plant_model._derivative in D, theta, w, q with the jet's inputs
  held; natural frequency |lambda| and damping ratio -Re lambda / |lambda| of each complex pair, or the
  real eigenvalues), and the net static pitch stiffness at constant depth, -(dM/dtheta + u dM/dw) [N m/rad]
  (w = u theta for a trimmed craft running level);
* the irregular head sea Hs 2 m, Tp 5 and 7 s, seed 0, throttle held for 5 m/s, heading held by a PD,
  90 s, dt 0.01 s (as tests/test_waves_on_plant.py): mean u, made good, min u, max |pitch|, % of steps with
  the jet ventilated;
* a long regular wave (amplitude 0.25 m, T 10 s, long-crested) head-on and following at the 5 m/s
  throttle: pitch RMS / slope RMS over 60-120 s, their correlation, and the mean u;
* Tables 4-5 (identification.identify_surge / identify_nomoto).

Benchmark-style figures, not assertions (tests/test_heave_pitch_si.py holds the claims).
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from pwc_sim_ros.physics.craft_parameters import CraftParameters, HeavePitchAddedMass
from pwc_sim_ros.physics.identification import (NOMOTO_TARGETS, SURGE_TARGETS, identify_nomoto, identify_surge,
                                                throttle_for_speed)
from pwc_sim_ros.physics.plant_model import _VECTOR, PlantModel, _derivative
from pwc_sim_ros.physics.waves import IrregularWaves

DT = 0.01
FULL_STEER = math.radians(24.0)
SPEEDS = (0.0, 2.0, 5.0, 6.0, 8.0)


def option(kind: HeavePitchAddedMass) -> CraftParameters:
    return CraftParameters(heave_pitch_added_mass=kind)


def straight_run(craft: CraftParameters, speed: float, settle: float = 40.0) -> PlantModel:
    """The plant on its steady straight run at the throttle for ``speed`` (calm water)."""
    thr = throttle_for_speed(speed, craft) if speed > 0.0 else 0.0
    plant = PlantModel(1, craft=craft)
    plant.reset(nu=[speed, 0, 0, 0, 0, 0], throttle=thr)
    plant.run(thr, 0.0, settle, DT)
    return plant


def heave_pitch_jacobian(plant: PlantModel, h: float = 1e-6) -> np.ndarray:
    """4 x 4 Jacobian of (D, theta, w, q)_dot in (D, theta, w, q) at the plant's state, jet inputs held."""
    k, craft = plant._k, plant.craft
    x0 = np.concatenate([plant.eta[0], plant.nu[0]])
    thr = float(plant.throttle[0])
    v2 = craft.jet_velocity(thr)
    gain = k.k_t * v2
    idx = (2, 4, 8, 10)
    jac = np.zeros((4, 4))
    for j, i in enumerate(idx):
        xs = np.repeat(x0[:, None], 2, axis=1)
        xs[i, 0] += h
        xs[i, 1] -= h
        f = np.array(_derivative(_VECTOR, k, list(xs), np.full(2, gain), np.full(2, v2), np.ones(2),
                                 np.zeros(2), [0.0] * 6, None, None))
        jac[:, j] = (f[list(idx), 0] - f[list(idx), 1]) / (2.0 * h)
    return jac


def calm_water_modes(craft: CraftParameters, speed: float) -> dict:
    """Heave/pitch modes of the linearised plant and the net static pitch stiffness at ``speed``."""
    plant = straight_run(craft, speed)
    jac = heave_pitch_jacobian(plant)
    lam, vec = np.linalg.eig(jac)
    modes = []
    seen = set()
    for i, lm in enumerate(lam):
        if i in seen:
            continue
        v = vec[:, i]
        pitchy = abs(v[1]) * 0.5 * craft.length > abs(v[0])      # bow/stern motion against heave [m]
        if abs(lm.imag) > 1e-9:
            j = int(np.argmin(np.abs(lam - np.conj(lm))))
            seen.add(j)
            wn = abs(lm)
            modes.append({'mode': 'pitch' if pitchy else 'heave', 'omega_n': wn, 'zeta': -lm.real / wn})
        else:
            modes.append({'mode': 'pitch' if pitchy else 'heave', 'real': lm.real})
        seen.add(i)
    # static pitch stiffness at constant depth: w = u theta; dM/dtheta, dM/dw from f_q = inv5 * M
    inv5 = plant._k.inv[4]
    u = float(plant.nu[0, 0])
    k_net = -(jac[3, 1] + u * jac[3, 2]) / inv5
    return {'speed': u, 'modes': modes, 'stiffness': k_net, 'stable': bool(np.all(lam.real < 0.0)),
            'max_real': float(np.max(lam.real))}


def head_sea(craft: CraftParameters, peak_period: float, seed: int = 0, duration: float = 90.0,
             speed: float = 5.0) -> dict:
    """Irregular head sea Hs 2 m at the 5 m/s throttle, heading held (tests/test_waves_on_plant.py)."""
    thr = throttle_for_speed(speed, craft)
    heading = math.pi
    sea = IrregularWaves(1, 2.0, peak_period, 0.0, seed=seed,
                         linear_damping=(craft.surge_damping_linear, craft.sway_damping_linear, craft.heave_damping),
                         lateral_force_depth=craft.lateral_force_depth, added_mass=craft.wave_added_mass,
                         pitch_damping=craft.pitch_damping, speed_terms=craft.pitch_speed_terms)
    plant = PlantModel(1, craft=craft, disturbances=[sea])
    plant.reset(eta=[0, 0, 0, 0, 0, heading], nu=[speed, 0, 0, 0, 0, 0], throttle=thr)
    u, pitch, vent, surge_force = [], [], 0, []
    steps = int(duration / DT)
    for _ in range(steps):
        err = math.remainder(heading - plant.eta[0, 5], 2.0 * math.pi)
        steer = min(max(1.5 * err - 0.3 * plant.nu[0, 5], -FULL_STEER), FULL_STEER)
        plant.step(thr, steer, DT)
        u.append(plant.nu[0, 0])
        pitch.append(plant.eta[0, 4])
        surge_force.append(plant.tau_ext[0, 0])
        vent += int(plant.jet_ventilated[0])
    made_good = (plant.eta[0, 0] * math.cos(heading) + plant.eta[0, 1] * math.sin(heading)) / duration
    return {'tp': peak_period, 'mean_u': float(np.mean(u)), 'made_good': made_good, 'min_u': float(np.min(u)),
            'max_pitch_deg': math.degrees(float(np.max(np.abs(pitch)))),
            'pitch_4sigma_deg': 4.0 * math.degrees(float(np.std(pitch))),
            'ventilated_pct': 100.0 * vent / steps, 'mean_wave_surge_N': float(np.mean(surge_force)),
            'capsized': bool(plant.capsized[0])}


def regular_wave_pitch(craft: CraftParameters, period: float, direction: float, speed: float = 5.0,
                       amplitude: float = 0.25) -> dict:
    """Pitch against the wave's slope in a long-crested regular wave (the peak component of an
    IrregularWaves sea, as tests/test_waves_on_plant.regular_wave); the craft heads North."""
    sea = IrregularWaves(1, 2.0 * amplitude, period, direction, spreading_s=None, seed=2,
                         linear_damping=(craft.surge_damping_linear, craft.sway_damping_linear, craft.heave_damping),
                         lateral_force_depth=craft.lateral_force_depth, added_mass=craft.wave_added_mass,
                         pitch_damping=craft.pitch_damping, speed_terms=craft.pitch_speed_terms)
    amp = np.zeros_like(sea.amplitude)
    amp[sea.peak_index] = amplitude
    sea.amplitude = amp
    thr = throttle_for_speed(speed, craft)
    plant = PlantModel(1, craft=craft, disturbances=[sea])
    plant.reset(nu=[speed, 0, 0, 0, 0, 0], throttle=thr)
    k = sea.wave_number[sea.peak_index]
    pitch, slope, u = [], [], []
    for i in range(int(120.0 / DT)):
        plant.step(thr, 0.0, DT)
        if (i + 1) * DT < 60.0:
            continue
        arg = sea._arg((i + 1) * DT, plant.eta[:, 0], plant.eta[:, 1])[0, sea.peak_index]
        rel = sea.component_direction[sea.peak_index] - plant.eta[0, 5]
        slope.append(amplitude * k * math.cos(rel) * math.sin(arg))     # dzeta/dx_l: rising ahead, bow up
        pitch.append(plant.eta[0, 4])
        u.append(plant.nu[0, 0])
    pitch, slope = np.array(pitch), np.array(slope)
    return {'period': period, 'ratio': float(np.std(pitch) / np.std(slope)),
            'correlation': float(np.corrcoef(pitch, slope)[0, 1]), 'mean_u': float(np.mean(u))}


def tables(craft: CraftParameters) -> list:
    rows = []
    for thr, speed, tc in SURGE_TARGETS:
        fit = identify_surge(craft, thr)
        rows.append(('surge', thr, 'u_ss', speed, fit.steady_state))
        rows.append(('surge', thr, 'T_d', tc, fit.time_constant))
    for speed, gain, tc in NOMOTO_TARGETS:
        k, t = identify_nomoto(craft, speed, math.radians(15.0), both_signs=True)
        rows.append(('Nomoto', speed, 'K', gain, k))
        rows.append(('Nomoto', speed, 'T', tc, t))
    return rows


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--quick', action='store_true', help='calm-water modes and one head sea only')
    args = ap.parse_args(argv)
    kinds = (HeavePitchAddedMass.EQ48, HeavePitchAddedMass.STRIP_THEORY)
    print('calm water, linearised heave/pitch (D, theta, w, q) about the straight run')
    for kind in kinds:
        craft = option(kind)
        for speed in SPEEDS:
            r = calm_water_modes(craft, speed)
            ms = '; '.join(f"{m['mode']} {m['omega_n']:.2f} rad/s zeta {m['zeta']:.3f}" if 'omega_n' in m
                           else f"{m['mode']} real {m['real']:+.2f} 1/s" for m in r['modes'])
            print(f"  {kind.value:13s} u {r['speed']:5.2f} m/s  K_net {r['stiffness']:8.0f} N m/rad  "
                  f"stable {r['stable']!s:5s}  {ms}")
    print('irregular head sea Hs 2 m, seed 0, throttle for 5 m/s, 90 s')
    for kind in kinds:
        craft = option(kind)
        for tp in ((5.0,) if args.quick else (5.0, 7.0)):
            r = head_sea(craft, tp)
            print(f"  {kind.value:13s} Tp {tp:.0f} s: mean u {r['mean_u']:.2f}, made good {r['made_good']:.2f}, "
                  f"min u {r['min_u']:.2f} m/s, max pitch {r['max_pitch_deg']:.1f} deg (4 sigma "
                  f"{r['pitch_4sigma_deg']:.1f}), ventilated {r['ventilated_pct']:.1f} %, mean wave surge "
                  f"{r['mean_wave_surge_N']:+.0f} N, capsized {r['capsized']}")
    if args.quick:
        return
    print('long regular wave, amplitude 0.25 m, T 10 s, 5 m/s throttle: pitch RMS / slope RMS')
    for kind in kinds:
        craft = option(kind)
        for name, direction in (('head', math.pi), ('following', 0.0)):
            r = regular_wave_pitch(craft, 10.0, direction)
            print(f"  {kind.value:13s} {name:9s}: ratio {r['ratio']:.3f}, correlation {r['correlation']:+.3f}, "
                  f"mean u {r['mean_u']:.2f} m/s")
    print('Tables 4-5 (ideal actuators)')
    rows = {kind: tables(option(kind)) for kind in kinds}
    for a, b in zip(*rows.values()):
        test, inp, q, target, v_eq = a
        v_st = b[4]
        print(f"  {test:6s} {inp:5} {q:4s} target {target:5.2f}  eq48 {v_eq:.3f} ({100 * (v_eq / target - 1):+.1f} %)"
              f"  strip {v_st:.3f} ({100 * (v_st / target - 1):+.1f} %)")


if __name__ == '__main__':
    main()
