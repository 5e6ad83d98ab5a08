"""Cross-check of the braking study: the optimal hip torque replayed through the 200 Hz
time-stepping simulator (:func:`replay`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pure_courses.body import RiderProfile, load_profile
from pure_courses.control import BalancePlane, PIConfig, make_scheme, nominal_designs
from pure_courses.model import OmniwheelMap, PlanarModel, params_for_rider
from pure_courses.study.braking import _SENSITIVITY_NAME
from pure_courses.study.braking_data import ConditionResult

__all__ = ["ReplayResult", "replay"]


@dataclass(frozen=True)
class ReplayResult:
    """The optimal hip torque replayed through the 200 Hz time-stepping simulator.

    ``t, x`` are the simulated times [s] and states; ``final_*`` compare with the collocation
    result at its final time and after ``settle_s`` more seconds of holding still.
    """

    t: np.ndarray
    x: np.ndarray
    tau_R: np.ndarray
    travel_error_m: float  # |s_sim(T) - s_opt(T)|
    max_speed_error_mps: float  # max |v_sim - v_opt| over [0, T]
    final_speed_mps: float  # |v_sim| after settling
    settled_travel_error_m: float  # |s_sim(T + settle) - s_opt(T)|


def replay(
    result: ConditionResult,
    profile: RiderProfile | None = None,
    stabiliser: tuple[float, float] = (150.0, 15.0),
    settle_s: float = 1.0,
) -> ReplayResult:
    """Cross-check: replay ``result``'s hip torque through the time-stepping simulator.

    :class:`~pure_courses.model.PlanarModel` (RK4, one step per 5 ms period) under
    :class:`~pure_courses.control.BalancePlane` with the condition's scheme at 200 Hz with a
    zero-order hold (PI off, friction off, ``tau_tilde`` from the applied hip torque without the
    TES filter, motor saturation applied), from the optimal cruise state.

    Parameters
    ----------
    result : ConditionResult
        A feasible condition with its trajectory.
    profile : RiderProfile, optional
        The rider the condition was solved for (default nominal).
    stabiliser : (float, float)
        ``(kp [N m/rad], kd [N m s/rad])`` of a light torso stabiliser,
        ``tau_R = tau_R*(t) + kp (zeta*(t) - zeta) + kd (zeta_dot*(t) - zeta_dot)``. The torso
        is an inverted pendulum on the hip (time constant ~0.23 s), so a purely open-loop
        replay, ``(0, 0)``, drifts off within a second.
    settle_s : float
        After ``T`` the final hip torque and the stabiliser hold the final lean this long [s].

    Returns
    -------
    ReplayResult
    """
    if not result.feasible or result.trajectory is None:
        raise ValueError("replay needs a feasible condition with its trajectory")
    profile = profile or load_profile("nominal")
    params = params_for_rider(profile.mass_kg, profile.height_m, friction=False)
    design = nominal_designs()[0]
    model = PlanarModel(params)
    wheels = OmniwheelMap(params)
    name = _SENSITIVITY_NAME[result.scheme]
    sens = {name: result.nu} if name else {}
    scheme = make_scheme(result.scheme, params.drivetrain.max_ball_rate_rad_s, **sens)
    plane = BalancePlane(design, scheme, PIConfig(enabled=False))
    traj = result.trajectory
    dt = design.dt
    r = params.planar.r
    t_final = float(traj.t[-1])
    steps = round((t_final + settle_s) / dt)
    x = tuple(float(v) for v in traj.x[0])
    kp, kd = stabiliser
    ts, xs, us = [0.0], [x], []
    for i in range(steps):
        tm = (i + 0.5) * dt  # hold the mid-period value over the period
        ref_ze = float(np.interp(tm, traj.t, traj.x[:, 2]))
        ref_zd = float(np.interp(tm, traj.t, traj.x[:, 5])) if tm < t_final else 0.0
        tau_R = traj.hip_torque_at(tm) + kp * (ref_ze - x[2]) + kd * (ref_zd - x[5])
        tau_R = max(-profile.torso.max_torque_nm, min(profile.torso.max_torque_nm, tau_R))
        tau_tilde = max(-1.0, min(1.0, -tau_R / profile.tau_p_ref_nm))
        cmd = plane.update(x[1], x[4], x[3], tau_tilde)
        tau = wheels.saturate(cmd, 0.0, 0.0)[0][0]
        x = model.step(x, tau, tau_R, 0.0, dt, 1, "rk4")
        ts.append((i + 1) * dt)
        xs.append(x)
        us.append(tau_R)
    t_arr, x_arr = np.array(ts), np.array(xs)
    in_t = t_arr <= t_final + 1e-9
    v_opt = np.interp(t_arr[in_t], traj.t, traj.x[:, 3]) * r
    k_final = int(np.flatnonzero(in_t)[-1])
    s_opt_final = r * float(traj.x[-1, 0])
    return ReplayResult(
        t=t_arr,
        x=x_arr,
        tau_R=np.array(us),
        travel_error_m=abs(r * x_arr[k_final, 0] - s_opt_final),
        max_speed_error_mps=float(np.abs(x_arr[in_t, 3] * r - v_opt).max()),
        final_speed_mps=abs(r * x_arr[-1, 3]),
        settled_travel_error_m=abs(r * x_arr[-1, 0] - s_opt_final),
    )
