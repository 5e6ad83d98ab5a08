"""The Gymnasium environment (pure_courses.env.CourseEnv, pure_courses/Course-v0)."""

from __future__ import annotations

import math
import sys
import types
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pure_courses
from pure_courses.api import ArgumentError
from pure_courses.env import CourseEnv

ENV_ID = "pure_courses/Course-v0"


@pytest.mark.slow
def test_env_checker_passes_without_warnings():
    for course in ("hallway-forward", "projected-sweep"):
        env = gymnasium.make(ENV_ID, course=course, render_mode="rgb_array")
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            check_env(env.unwrapped)
        env.close()


def _random_rollout(course: str, seed: int, steps: int = 1000) -> tuple[np.ndarray, list]:
    env = gymnasium.make(ENV_ID, course=course)
    space = env.observation_space
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    out, ends = [obs], []
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert obs in space and math.isfinite(reward)
        out.append(obs)
        if terminated or truncated:
            ends.append(info["reason"])
            obs, _ = env.reset()
            out.append(obs)
    env.close()
    return np.array(out), ends


@pytest.mark.parametrize("course", ["slalom", "projected-sweep", "braking"])
@pytest.mark.slow
def test_random_steps_run_and_are_deterministic_for_a_seed(course):
    a, _ = _random_rollout(course, seed=7)
    b, _ = _random_rollout(course, seed=7)
    assert a.shape[0] >= 1001 and np.array_equal(a, b)
    c, _ = _random_rollout(course, seed=8, steps=200)
    assert not np.array_equal(a[:201], c[:201])  # other actions, another ride


def test_observation_reads_the_loop():
    env = CourseEnv("hallway-forward")
    obs, info = env.reset(seed=0)
    sim = env.sim
    start = env.course.start
    assert (
        info["reason"] == "running" and info["t"] == 0.0 and info["score_card"].reason == "running"
    )
    assert obs[3] == pytest.approx(math.cos(start.heading_rad), abs=1e-6)
    assert obs[4] == pytest.approx(math.sin(start.heading_rad), abs=1e-6)
    # the route ahead is ahead: the first point along +x of the body, 0.5 m on
    assert obs[10] == pytest.approx(0.5, abs=0.05) and abs(obs[11]) < 0.05
    for _ in range(150):
        obs, *_ = env.step([0.8, 0.0, 0.0])
    lp = sim.loop
    assert obs[0] == pytest.approx(lp.r * lp.x_f[3], rel=1e-5) and obs[0] > 0.2  # it rides on
    assert obs[5] == pytest.approx(lp.x_f[2], rel=1e-5) and obs[5] > 0.05  # leaning forward
    rays = obs[22:30]
    assert 0 < rays.min() and rays.max() <= env.ray_range_m
    # ray 2 looks left, ray 6 right: in a hallway they add up to its width (centre to each edge)
    width = env.course.hallways[0].width
    assert rays[2] + rays[6] == pytest.approx(width, abs=0.05)


def test_projected_obstacles_and_light_are_observed():
    env = CourseEnv("projected-sweep")
    obs, _ = env.reset(seed=0)
    ob = env.course.projected_obstacles[0]
    block = obs[30:36]
    assert block[0] == 1.0 and block[5] == pytest.approx(ob.radius or max(ob.size) / 2)
    x, y = env.sim.world.pos
    ox, oy = ob.position(0.0)
    assert math.hypot(block[1], block[2]) == pytest.approx(math.hypot(ox - x, oy - y), rel=1e-5)
    assert len(env.course.projected_obstacles) == 1 and obs[36] == 0.0  # the second slot: empty
    for _ in range(30):
        obs, *_ = env.step([0.6, 0.0, 0.0])
    # relative velocity: the obstacle's along its path minus the device's, in the body frame
    sim, t = env.sim, env.sim.t
    (ox, oy), (px, py) = ob.position(t), ob.position(t - 0.01)
    vx, vy = sim.loop.velocity_world()
    c, s = math.cos(sim.loop.psi), math.sin(sim.loop.psi)
    dvx, dvy = (ox - px) / 0.01 - vx, (oy - py) / 0.01 - vy
    assert math.hypot(ox - px, oy - py) > 0.001 and math.hypot(vx, vy) > 0.05  # both move
    assert obs[33] == pytest.approx(c * dvx + s * dvy, abs=1e-5)
    assert obs[34] == pytest.approx(-s * dvx + c * dvy, abs=1e-5)
    braking = CourseEnv("braking")
    obs, _ = braking.reset(seed=0)
    assert obs[-1] == 0.0
    for _ in range(400):
        obs, _, terminated, _, _ = braking.step([1.0, 0.0, 0.0])
        if obs[-1] == 1.0 or terminated:
            break
    assert obs[-1] == 1.0 and any(braking.sim.world.indicator_red)


def test_action_is_scaled_to_the_rom_and_the_torso_limits_still_apply():
    env = CourseEnv("hallway-forward", rider="mwcu-novice")
    env.reset(seed=0)
    torso = env.profile.torso
    env.step([1.0, -1.0, 0.5])
    assert env.sim.target == pytest.approx(
        (torso.lean_forward_rad, -torso.lean_side_rad, 0.5 * torso.twist_rad)
    )
    env.step([-3.0, 0.0, 0.0])  # beyond the box: clipped
    assert env.sim.target[0] == pytest.approx(-torso.lean_backward_rad)
    lo, hi = env.profile.sagittal_range_rad
    zeta_dot = 0.0
    for _ in range(30):
        before = env.sim.loop.torso.ref_f
        env.step([1.0, 0.0, 0.0])
        zeta_dot = max(zeta_dot, abs(env.sim.loop.torso.ref_f - before) / 0.01)
        assert lo - 1e-9 <= env.sim.loop.torso.ref_f <= hi + 1e-9
    assert zeta_dot <= torso.max_lean_rate_rad_s + 1e-6  # the lean rate limit holds


def _episode(env, action, **reset):
    env.reset(**reset)
    total, infractions = 0.0, []
    while True:
        _obs, reward, terminated, truncated, info = env.step(action)
        total += reward
        infractions += info["infractions"]
        if terminated or truncated:
            return total, terminated, truncated, info, infractions


@pytest.mark.slow
def test_reward_is_progress_minus_the_cards_penalties():
    env = CourseEnv("slalom", fall_penalty=40.0)
    total, terminated, truncated, info, infractions = _episode(env, [0.4, 0.0, 0.0], seed=0)
    card = info["score_card"]
    assert terminated and not truncated and card.reason == info["reason"] != "running"
    pens = env.course.scoring.penalties
    kinds = [i.kind for i in card.infractions if i.kind != "timeout"]
    assert sorted(infractions) == sorted(kinds) and kinds  # this ride collects some
    # the course's fall/timeout penalties are the score's failure factor, not the reward's
    weights = {**{k: 100 * getattr(pens, k) for k in vars(pens)}, "fall": 40.0}
    expected = 100 * card.terms["route_completion"] - sum(weights[k] for k in kinds)
    assert total == pytest.approx(expected, abs=1e-6)
    # other weights, the same ride
    env2 = CourseEnv("slalom", progress_weight=2.0, penalty_weight=0.0, fall_penalty=0.0)
    total2, *_ = _episode(env2, [0.4, 0.0, 0.0], seed=0)
    assert total2 == pytest.approx(200 * card.terms["route_completion"], abs=1e-6)


def test_goal_terminates_and_time_limit_truncates():
    env = CourseEnv("braking")
    obs, info = env.reset(seed=0)
    for _k in range(3000):  # forward until the light turns red, then brake
        action = [0.8, 0.0, 0.0] if obs[-1] == 0.0 else [-1.0, 0.0, 0.0]
        obs, _reward, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    assert terminated and not truncated and info["reason"] == "stopped"
    assert info["score_card"].completed and info["score"] == pytest.approx(100.0)
    with pytest.raises(RuntimeError, match="call reset"):
        env.step([0.0, 0.0, 0.0])
    short = CourseEnv("slalom", time_limit_s=0.5, time_penalty=2.0)
    total, terminated, truncated, info, _ = _episode(short, [0.0, 0.0, 0.0], seed=0)
    assert truncated and not terminated and info["reason"] == "timeout"
    missed = info["score_card"].counts()["missed_checkpoint"]  # the card judges the gates
    assert missed == len(short.course.checkpoints) > 0
    penalty = 100 * short.course.scoring.penalties.missed_checkpoint * missed
    assert info["t"] == pytest.approx(0.5) and total == pytest.approx(-1.0 - penalty, abs=0.01)


def test_reset_options_switch_course_and_generated_family(monkeypatch):
    env = CourseEnv("slalom")
    env.reset(seed=0, options={"course": "braking"})
    assert env.sim.course.name == "braking"
    with pytest.raises(ArgumentError, match=r"^options: unknown key 'map'"):
        env.reset(options={"map": "x"})
    hallway = pure_courses.load_course("hallway-forward").to_dict()
    calls = []
    fake = types.ModuleType("pure_courses.course.generate")
    fake.families = lambda: ["corridor"]
    fake.generate_course = lambda family, seed, **params: (
        calls.append((family, seed, params))
        or {
            **hallway,
            "name": f"{family}-{seed}",
        }
    )
    monkeypatch.setitem(sys.modules, "pure_courses.course.generate", fake)
    obs, _ = env.reset(seed=1, options={"family": "corridor", "seed": 4, "params": {"n": 2}})
    assert env.sim.course.name == "corridor-4" and calls == [("corridor", 4, {"n": 2})]
    assert obs in env.observation_space
    with pytest.raises(ArgumentError, match=r"^options\.family: unknown course family 'maze'"):
        env.reset(options={"family": "maze"})
    monkeypatch.setitem(sys.modules, "pure_courses.course.generate", None)  # not installed
    with pytest.raises(ArgumentError, match="no course generator"):
        env.reset(options={"family": "corridor", "seed": 1})


def test_reset_rides_a_course_of_the_real_generator():
    from pure_courses.course.generate import families, generate_course

    env = CourseEnv("slalom")
    for family in families():
        obs, _ = env.reset(seed=0, options={"family": family, "seed": 3})
        assert env.sim.course.name == generate_course(family, 3)["name"]
        assert obs in env.observation_space
        obs, *_ = env.step([0.3, 0.0, 0.0])
        assert np.all(np.isfinite(obs))
    env.reset(seed=0, options={"family": "turn", "seed": 5, "params": {"angle_deg": 90}})
    assert env.sim.course.name == generate_course("turn", 5, angle_deg=90)["name"]


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"course": "no-such-course"}, "course"),
        ({"rider": "nobody"}, "rider"),
        ({"scheme": "hacs9"}, "scheme"),
        ({"nu_p": 3.0}, "nu_p"),
        ({"n_rays": 0}, "n_rays"),
        ({"render_mode": "ascii"}, "render_mode"),
        ({"penalty_weights": {"speeding": 1.0}}, "penalty_weights"),
    ],
)
@pytest.mark.filterwarnings("ignore:.*render_mode='ascii'")  # gymnasium.make's own warning
def test_bad_construction_names_the_argument(kwargs, name):
    with pytest.raises(ArgumentError, match=rf"^{name}: "):
        gymnasium.make(ENV_ID, **kwargs)


@pytest.mark.parametrize(
    "action",
    [[0.1, 0.2], np.zeros((3, 1)), [float("nan"), 0.0, 0.0], [0.0, float("inf"), 0.0], "lean"],
)
def test_bad_action_is_refused_before_the_physics(action):
    env = CourseEnv("hallway-forward")
    env.reset(seed=0)
    state = (env.sim.step_index, env.sim.loop.x_f)
    with pytest.raises(ArgumentError, match=r"^action: "):
        env.step(action)
    assert (env.sim.step_index, env.sim.loop.x_f) == state  # nothing advanced
    obs, *_ = env.step([0.0, 0.0, 0.0])  # and the run goes on
    assert np.isfinite(obs).all()


@pytest.mark.slow
def test_vector_envs_match_single_envs():
    actions = np.random.default_rng(0).uniform(-1, 1, (60, 2, 3)).astype(np.float32)
    vec = gymnasium.make_vec(ENV_ID, num_envs=2, vectorization_mode="sync", course="slalom")
    obs, info = vec.reset(seed=[3, 4])
    seen = [obs]
    for a in actions:
        obs, _reward, _terminated, _truncated, info = vec.step(a)
        seen.append(obs)
    vec.close()
    assert info["score_card"].shape == (2,)
    for k, seed in enumerate((3, 4)):
        env = gymnasium.make(ENV_ID, course="slalom")
        single = [env.reset(seed=seed)[0]] + [env.step(a[k])[0] for a in actions]
        assert np.array_equal(np.array(single), np.array(seen)[:, k])
    async_vec = gymnasium.make_vec(ENV_ID, num_envs=2, vectorization_mode="async", course="slalom")
    obs, _ = async_vec.reset(seed=[3, 4])
    for a in actions:
        obs, *_ = async_vec.step(a)
    async_vec.close()
    assert np.array_equal(obs, seen[-1])


@pytest.mark.slow
def test_render_modes():
    env = gymnasium.make(ENV_ID, course="slalom", render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(20):
        env.step([0.5, 0.0, 0.0])
    frame = env.render()
    assert frame.shape == (720, 1280, 3) and frame.dtype == np.uint8 and frame.std() > 10
    env.close()
    human = CourseEnv("slalom", render_mode="human")  # the window, on SDL's dummy driver here
    human.reset(seed=0)
    human.step([0.5, 0.0, 0.0])
    assert human._window is not None and human.render() is None
    human.close()
    with pytest.warns(UserWarning, match="nothing to render"):
        assert CourseEnv("slalom").render() is None
