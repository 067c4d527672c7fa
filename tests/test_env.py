"""The Gymnasium environment linescan/KheperaSot-v1, single and batched."""

from __future__ import annotations

from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import linescan  # noqa: F401 (registers the environment)
from linescan.behaviour.features import PERCEPT_FEATURES
from linescan.env import ENV_ID, EnvSpec, KheperaSotEnv, KheperaSotVectorEnv, RewardSpec
from linescan.errors import InputError


def test_the_numbers_are_pinned() -> None:
    assert EnvSpec() == EnvSpec(time_limit=60.0, kickoff="random", reward=RewardSpec())
    assert RewardSpec() == RewardSpec(
        progress=10.0, goal=10.0, own_goal=-10.0, conceded=-5.0, move=0.0
    )


def obs_bytes(obs: object) -> bytes:
    if isinstance(obs, dict):
        return b"".join(obs[key].tobytes() for key in sorted(obs))
    return obs.tobytes()


@pytest.mark.parametrize(
    ("observe", "perceive"),
    [("scanline", "best"), ("all", "best"), ("percept", "best"), ("percept", "truth")],
)
def test_check_env_passes(observe: str, perceive: str) -> None:
    env = gym.make(ENV_ID, observe=observe, perceive=perceive, render_mode="rgb_array")
    check_env(env.unwrapped, skip_render_check=False)
    env.close()


@pytest.mark.parametrize("observe", ["scanline", "all", "percept"])
def test_the_vector_env_observes_in_its_space(observe: str) -> None:
    # What check_env checks of a single environment, for the batched one.
    envs = KheperaSotVectorEnv(3, observe=observe, spec=EnvSpec(time_limit=0.5))
    single = KheperaSotEnv(observe=observe)
    assert envs.single_observation_space == single.observation_space
    obs, _ = envs.reset(seed=2)
    assert envs.observation_space.contains(obs)
    rng = np.random.default_rng(0)
    for _ in range(12):  # through an autoreset
        obs, *_ = envs.step(rng.uniform(-1, 1, (3, 2)))
        assert envs.observation_space.contains(obs)


def turned_scenes(observe: str) -> list[tuple[object, np.ndarray]]:
    """The observation and scanline of a scene and of the same scene turned by π."""
    out = []
    for sign in (1.0, -1.0):
        env = KheperaSotEnv(observe=observe)
        env.reset(seed=0)
        heading = 0.3 + (0.0 if sign > 0 else np.pi)
        platform = env._episodes.platform
        platform.place([[0.2 * sign, 0.1 * sign, heading]], [0.4 * sign, 0.15 * sign])
        out.append((env._episodes.observation(), platform.observe().scanline.copy()))
    return out


@pytest.mark.parametrize("observe", ["scanline", "all", "percept"])
def test_a_scene_turned_by_pi_is_told_apart(observe: str) -> None:
    (first, scan_a), (turned, scan_b) = turned_scenes(observe)
    # The camera alone cannot tell the goals apart: the turned scene looks the same...
    np.testing.assert_array_equal(scan_a, scan_b)
    # ...but the odometry from the placement says which way the robot attacks.
    assert obs_bytes(first) != obs_bytes(turned)
    if observe == "percept":
        names = list(PERCEPT_FEATURES)
        cos, sin = names.index("cos_heading"), names.index("sin_heading")
        np.testing.assert_allclose(first[0, [cos, sin]], [np.cos(0.3), np.sin(0.3)], rtol=1e-6)
        np.testing.assert_allclose(turned[0, [cos, sin]], [-np.cos(0.3), -np.sin(0.3)], rtol=1e-6)
        attack, own = names.index("attack_goal_bearing"), names.index("own_goal_bearing")
        assert first[0, attack] == pytest.approx(turned[0, own])
    else:
        np.testing.assert_allclose(first["pose"][0], [0.2 / 0.525, 0.1 / 0.34, *_cs(0.3)], 1e-6)
        np.testing.assert_allclose(turned["pose"][0], -first["pose"][0], rtol=1e-6)


def _cs(angle: float) -> list[float]:
    return [np.cos(angle), np.sin(angle)]


def test_the_percept_layout_is_pinned() -> None:
    assert len(PERCEPT_FEATURES) == 30
    assert PERCEPT_FEATURES == (
        "ball_seen", "ball_bearing", "ball_width",
        "ball_known", "ball_belief_bearing", "ball_belief_distance", "ball_x", "ball_y", "ball_age",
        "goal_seen", "goal_bearing", "attack_goal_bearing", "own_goal_bearing",
        "robot_seen", "robot_bearing", "robot_width",
        "ir0", "ir1", "ir2", "ir3", "ir4", "ir5", "ir6", "ir7",
        "x", "y", "cos_heading", "sin_heading", "speed", "turn_rate",
    )  # fmt: skip
    env = KheperaSotEnv(observe="percept")
    assert env.observation_space == gym.spaces.Box(-1.5, 1.5, (30,), np.float32)
    obs, _ = env.reset(seed=1)
    assert obs.shape == (30,) and obs.dtype == np.float32


def test_best_and_truth_percepts_differ_on_the_same_episode() -> None:
    seen = {}
    for perceive in ("best", "truth"):
        env = KheperaSotEnv(observe="percept", perceive=perceive)
        env.reset(seed=3)
        rows = [env.step(np.array([0.5, -0.5]))[0] for _ in range(20)]
        seen[perceive] = np.array(rows)
    ir = slice(PERCEPT_FEATURES.index("ir0"), PERCEPT_FEATURES.index("ir7") + 1)
    # The same robot and sensors, perceived two ways.
    np.testing.assert_array_equal(seen["best"][:, ir], seen["truth"][:, ir])
    assert not np.array_equal(seen["best"], seen["truth"])


def pushed_rewards(spec: EnvSpec) -> np.ndarray:
    env = KheperaSotEnv(spec=spec)
    env.reset(seed=0)
    env._episodes.platform.place([[0.0, 0.0, 0.0]], [0.08, 0.0])
    env._episodes.rebase()
    return np.array([env.step(np.array([1.0, 0.9]))[1] for _ in range(20)])


def test_the_default_reward_is_unchanged_and_the_move_term_pays_for_closing_in() -> None:
    default = pushed_rewards(EnvSpec())
    # The default rewards of this seeded push, as before the move term existed.
    np.testing.assert_array_equal(default[:3], [0.0, 0.0, 0.025774961334247837])
    assert default.sum() == pytest.approx(2.0778215095325585, abs=1e-12)
    moved = pushed_rewards(EnvSpec(reward=RewardSpec(move=2.0)))
    # 2 per metre the robot's centre closed on the ball's in each step.
    np.testing.assert_allclose(
        (moved - default)[:3], [0.005739079565628913, 0.015183232779849759, 0.01582852524729879]
    )
    assert moved.sum() == pytest.approx(2.1070506524338457, abs=1e-12)


def test_spaces_and_a_top_view() -> None:
    env = gym.make(ENV_ID, observe="all", render_mode="rgb_array")
    obs, info = env.reset(seed=1)
    assert obs["scanline"].shape == (64,) and obs["scanline"].dtype == np.uint8
    assert obs["proximity"].shape == (8,) and obs["proximity"].dtype == np.int16
    assert obs["encoders"].dtype == np.int64
    assert env.action_space.shape == (2,)
    frame = env.render()
    assert frame.shape == (136, 238, 3) and frame.dtype == np.uint8
    # The ball is drawn in its yellow.
    assert np.any(np.all(frame == (235, 215, 40), axis=-1))
    assert info["time"] == 0.0


def run_episode(env: gym.Env, seed: int, steps: int = 30) -> list[bytes]:
    obs, _ = env.reset(seed=seed)
    out = [obs_bytes(obs)]
    rng = np.random.default_rng(0)
    for _ in range(steps):
        obs, reward, *_ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        out.append(obs_bytes(obs) + np.float64(reward).tobytes())
    return out


def test_reset_with_a_seed_is_reproducible_to_the_byte() -> None:
    env = gym.make(ENV_ID)
    first = run_episode(env, 5)
    assert run_episode(env, 5) == first
    assert run_episode(gym.make(ENV_ID), 5) == first
    assert run_episode(env, 6) != first
    percept = gym.make(ENV_ID, observe="percept")
    assert run_episode(percept, 5) == run_episode(percept, 5)


def test_actions_are_clipped_and_nan_is_refused() -> None:
    env = KheperaSotEnv()
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.array([7.0, -7.0]))
    np.testing.assert_allclose(env._episodes.platform.truth.wheel_speeds, [[0.3, -0.3]])
    with pytest.raises(InputError, match="NaN"):
        env.step(np.array([np.nan, 0.0]))
    with pytest.raises(InputError, match="shape"):
        env.step(np.zeros(3))
    with pytest.raises(InputError, match="numbers"):
        env.step(["a", "b"])
    with pytest.raises(InputError, match="reset"):
        KheperaSotEnv().step(np.zeros(2))


def test_bad_constructor_arguments_are_input_errors() -> None:
    with pytest.raises(InputError, match="render_mode"):
        KheperaSotEnv(render_mode="human")
    with pytest.raises(InputError, match="observe"):
        KheperaSotEnv(observe="pixels")
    with pytest.raises(InputError, match=r"^perceive must be one of best, truth; got 'fuzzy'$"):
        KheperaSotEnv(observe="percept", perceive="fuzzy")
    with pytest.raises(InputError, match=r"RewardSpec\.move must be finite"):
        RewardSpec(move=float("inf"))
    with pytest.raises(InputError, match=r"EnvSpec\.time_limit must be > 0\.0; got 0\.0"):
        EnvSpec(time_limit=0.0)
    with pytest.raises(InputError, match=r"EnvSpec\.kickoff must be one of rules, random"):
        EnvSpec(kickoff="centre")
    with pytest.raises(InputError, match=r"RewardSpec\.goal must be finite"):
        RewardSpec(goal=float("nan"))
    with pytest.raises(InputError, match=r"EnvSpec\.reward must be a RewardSpec; got dict"):
        EnvSpec(reward={"goal": 1.0})  # type: ignore[arg-type]
    with pytest.raises(InputError, match="EnvSpec"):
        KheperaSotEnv(spec={"time_limit": 5})  # type: ignore[arg-type]
    with pytest.raises(InputError, match="WorldSpec"):
        KheperaSotEnv(world=1)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="num_envs"):
        KheperaSotVectorEnv(0)
    with pytest.raises(InputError, match="render_mode"):
        KheperaSotVectorEnv(2, render_mode="human")


def test_both_environments_check_their_arguments_in_one_place() -> None:
    from linescan.env.episodes import RENDER_MODES, check_arguments
    from linescan.world import DEFAULT_WORLD

    spec = EnvSpec()
    assert check_arguments(None, spec, "all", DEFAULT_WORLD) == (
        None,
        spec,
        "all",
        DEFAULT_WORLD,
        "best",
    )
    assert KheperaSotEnv.metadata["render_modes"] == list(RENDER_MODES)
    assert KheperaSotVectorEnv.metadata["render_modes"] == list(RENDER_MODES)
    message = r"^render_mode must be None or 'rgb_array'; got 'human'$"
    for make in (KheperaSotEnv, lambda **kw: KheperaSotVectorEnv(2, **kw)):
        with pytest.raises(InputError, match=message):
            make(render_mode="human")


def test_a_goal_terminates_with_the_bonus_and_the_limit_truncates() -> None:
    env = KheperaSotEnv(spec=EnvSpec(time_limit=0.5))
    env.reset(seed=0)
    platform = env._episodes.platform
    platform.place([[0.2, -0.2, 0.0]], [0.45, 0.0], ball_velocity=[[0.6, 0.0]])
    env._episodes._ball_x[:] = 0.45
    rewards, ends = [], []
    for _ in range(10):
        _, reward, terminated, truncated, info = env.step(np.zeros(2))
        rewards.append(reward)
        ends.append((terminated, truncated))
        if terminated or truncated:
            break
    assert ends[-1] == (True, False)
    assert rewards[-1] == 10.0
    assert all(r > 0 for r in rewards[:-1])  # the ball rolls towards the goal
    np.testing.assert_array_equal(info["score"], [1, 0])
    env.reset(seed=0)
    for i in range(10):
        _, _, terminated, truncated, _ = env.step(np.zeros(2))
        assert truncated == (i == 9) and not terminated


def test_an_own_goal_is_penalised() -> None:
    env = KheperaSotEnv()
    env.reset(seed=0)
    env._episodes.platform.place([[-0.33, 0.0, np.pi]], [-0.40, 0.0])
    env._episodes._ball_x[:] = -0.40
    for _ in range(40):
        _, reward, terminated, _, info = env.step(np.ones(2))
        if terminated:
            break
    assert terminated and reward == -10.0 and info["own_goals"] == 1


def test_the_batched_vector_env_steps_resets_and_reproduces() -> None:
    def run(seed: int) -> list[bytes]:
        envs = gym.make_vec(
            ENV_ID,
            num_envs=3,
            vectorization_mode="vector_entry_point",
            spec=EnvSpec(time_limit=0.5),
        )
        assert isinstance(envs.unwrapped, KheperaSotVectorEnv)
        obs, _ = envs.reset(seed=seed)
        assert obs["scanline"].shape == (3, 64) and obs["scanline"].dtype == np.uint8
        assert obs["pose"].shape == (3, 4) and obs["pose"].dtype == np.float32
        out = [obs_bytes(obs)]
        rng = np.random.default_rng(1)
        for i in range(12):
            obs, reward, terminated, truncated, _ = envs.step(rng.uniform(-1, 1, (3, 2)))
            assert reward.shape == (3,)
            # Every episode is truncated after 10 steps and reset on the next.
            assert np.all(truncated == (i == 9)) and not terminated.any()
            if i == 10:
                assert np.all(reward == 0.0)
            out.append(obs_bytes(obs) + reward.tobytes())
        envs.close()
        return out

    assert run(3) == run(3)
    assert run(3) != run(4)


def test_async_vector_env_with_two_workers() -> None:
    envs = gym.vector.AsyncVectorEnv([lambda: gym.make(ENV_ID) for _ in range(2)])
    try:
        obs, _ = envs.reset(seed=[7, 8])
        assert obs["scanline"].shape == (2, 64)
        for _ in range(5):
            obs, reward, *_ = envs.step(np.zeros((2, 2), dtype=np.float32))
        assert obs["scanline"].shape == (2, 64) and reward.shape == (2,)
        single = gym.make(ENV_ID)
        first, _ = single.reset(seed=7)
        for _ in range(5):
            first, *_ = single.step(np.zeros(2, dtype=np.float32))
        for key in ("scanline", "pose"):
            np.testing.assert_array_equal(obs[key][0], first[key])
    finally:
        envs.close()


def test_the_vector_env_observes_a_dict_and_renders() -> None:
    envs = KheperaSotVectorEnv(2, render_mode="rgb_array", observe="all")
    obs, _ = envs.reset(seed=0)
    assert obs["proximity"].shape == (2, 8) and obs["encoders"].shape == (2, 2)
    assert envs.observation_space.contains(obs)
    frames = envs.render()
    assert len(frames) == 2 and frames[0].shape == (136, 238, 3)
    assert KheperaSotVectorEnv(1).render() is None
    with pytest.raises(InputError, match="reset"):
        KheperaSotVectorEnv(1).step(np.zeros((1, 2)))
    with pytest.raises(InputError, match="seed"):
        envs.reset(seed=-1)
    envs.reset(seed=[1, 2])
    with pytest.raises(InputError, match="shape"):
        envs.step(np.zeros((3, 2)))
    assert replace(EnvSpec(), time_limit=1.0).time_limit == 1.0


def test_import_linescan_stays_light_and_the_module_prefix_works() -> None:
    import subprocess
    import sys

    code = (
        "import sys, linescan, gymnasium;"
        "assert 'linescan/KheperaSot-v1' in gymnasium.registry;"
        "assert 'pymunk' not in sys.modules and 'linescan.env' not in sys.modules;"
        "env = gymnasium.make('linescan:linescan/KheperaSot-v1');"
        "assert env.reset(seed=0)[0]['scanline'].shape == (64,)"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
