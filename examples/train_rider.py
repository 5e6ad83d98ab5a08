"""Learn a rider for a course with the cross-entropy method over a linear policy (numpy only).

    .venv/bin/python examples/train_rider.py                     hallway-forward, ~1-3 min
    .venv/bin/python examples/train_rider.py --render            then watch the learned rider
    .venv/bin/python examples/train_rider.py --frame end.png     save the last frame as PNG

The policy is ``action = tanh(W · obs / scale + b)`` on the environment's observation (the
route ahead, rays to the walls, own motion and lean...), 3 × (43 + 1) numbers. Each iteration
draws ``--population`` parameter vectors from a Gaussian, rides one episode with each
(``pure_courses/Course-v0``, reward in score points: progress minus infraction penalties, minus
``--time-penalty`` per second), and refits the Gaussian to the ``--elite`` best. The learned rider
is then ridden once more on the course's own time limit and its score card printed.
"""

from __future__ import annotations

import argparse
import time

import gymnasium
import numpy as np

import pure_courses  # noqa: F401  (registers pure_courses/Course-v0 with gymnasium)


def observation_scale(env) -> np.ndarray:
    """Rough magnitudes of the observation's entries, so one step size suits every weight."""
    high = env.observation_space.high.astype(np.float64)
    scale = np.minimum(high, 3.0)  # distances and speeds: metres and m/s of a room
    scale[5:10] = 0.3  # lean, twist and tilt [rad]
    return scale


def act(params: np.ndarray, obs: np.ndarray, scale: np.ndarray) -> np.ndarray:
    w = params.reshape(3, -1)
    return np.tanh(w[:, :-1] @ (obs / scale) + w[:, -1]).astype(np.float32)


def episode(env, params, scale, seed: int = 0) -> tuple[float, dict]:
    obs, info = env.reset(seed=seed)
    total = 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(act(params, obs, scale))
        total += reward
        if terminated or truncated:
            return total, info


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--course", default="hallway-forward", help="course (default: hallway-forward)")
    ap.add_argument("--iterations", type=int, default=12)
    ap.add_argument("--population", type=int, default=16)
    ap.add_argument("--elite", type=int, default=4)
    ap.add_argument("--std", type=float, default=0.5, help="initial spread of the parameters")
    ap.add_argument("--train-seconds", type=float, default=20.0, help="episode limit in training")
    ap.add_argument("--time-penalty", type=float, default=1.0, help="reward points per second")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--render", action="store_true", help="show the learned rider in a window")
    ap.add_argument("--frame", metavar="PNG", help="save the learned ride's last frame")
    args = ap.parse_args()

    env = gymnasium.make(
        "pure_courses/Course-v0",
        course=args.course,
        time_limit_s=args.train_seconds,
        time_penalty=args.time_penalty,
    )
    scale = observation_scale(env)
    n = 3 * (env.observation_space.shape[0] + 1)
    rng = np.random.default_rng(args.seed)
    mean, std = np.zeros(n), np.full(n, args.std)
    t0 = time.perf_counter()
    for it in range(args.iterations):
        pop = mean + std * rng.standard_normal((args.population, n))
        results = [episode(env, p, scale) for p in pop]
        returns = np.array([r for r, _ in results])
        order = np.argsort(returns)[::-1][: args.elite]
        elite = pop[order]
        mean, std = elite.mean(axis=0), elite.std(axis=0) + 0.02  # a floor keeps it searching
        best = results[order[0]][1]
        print(
            f"iteration {it + 1:2d}/{args.iterations}: return best {returns[order[0]]:7.1f}"
            f"  elite mean {returns[order].mean():7.1f}  population mean {returns.mean():7.1f}"
            f"  best ends '{best['reason']}' at {best['t']:.2f} s  ({time.perf_counter() - t0:.0f} s)",
            flush=True,
        )
    env.close()

    mode = "human" if args.render else ("rgb_array" if args.frame else None)
    final = gymnasium.make("pure_courses/Course-v0", course=args.course, render_mode=mode)
    total, info = episode(final, mean, scale)
    card = info["score_card"]
    print(
        f"learned rider on {args.course}: {card.reason} in {card.time_s:.2f} s, "
        f"score {card.score:.1f}, infractions {[i.kind for i in card.infractions] or 'none'}, "
        f"return {total:.1f}"
    )
    if args.frame:
        from PIL import Image

        Image.fromarray(final.render()).save(args.frame)
        print(f"last frame: {args.frame}")
    final.close()


if __name__ == "__main__":
    main()
