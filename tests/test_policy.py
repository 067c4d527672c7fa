"""The learned policy: its file, PolicyPlayer's wheel speeds, training and the match condition."""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from linescan.behaviour.features import PERCEPT_FEATURES
from linescan.behaviour.policy import (
    POLICY_FORMAT,
    POLICY_KEYS,
    Policy,
    PolicyPlayer,
    load_policy,
    load_shipped_policy,
)
from linescan.errors import DataFileError, InputError
from linescan.platform.simulated import pitch_description, robot_description
from linescan.representations.percept import Percept
from linescan.representations.robot import Observation

F = len(PERCEPT_FEATURES)


def tiny_file() -> dict:
    """A hand-written two-layer policy: a tanh unit on the ball and the heading, one on IR 2."""
    w0 = np.zeros((2, F))
    w0[0, PERCEPT_FEATURES.index("ball_seen")] = 2.0
    w0[0, PERCEPT_FEATURES.index("cos_heading")] = 1.0
    w0[1, PERCEPT_FEATURES.index("ir2")] = 4.0
    return {
        "format": POLICY_FORMAT,
        "linescan_version": "0.1.0",
        "observe": "percept",
        "perceive": "best",
        "features": list(PERCEPT_FEATURES),
        "activation": "tanh",
        "layers": [
            {"weight": w0.tolist(), "bias": [-1.0, 0.0]},
            {"weight": [[0.5, -0.25], [-0.5, 2.0]], "bias": [0.1, 0.0]},
        ],
    }


def one_robot() -> tuple[Observation, Percept]:
    labels = np.zeros((1, 64), dtype=np.int8)
    labels[0, 28:36] = 1  # the ball, centred
    observation = Observation(
        time=0.0,
        scanline=np.zeros((1, 64), dtype=np.uint8),
        proximity=np.array([[0, 0, 512, 0, 0, 0, 0, 0]], dtype=np.int16),
        encoders=np.zeros((1, 2), dtype=np.int64),
        placement=np.array([[0.1, 0.0, 0.0]]),
    )
    return observation, Percept.from_labels(labels)


def test_a_hand_written_policy_gives_pinned_wheel_speeds() -> None:
    player = PolicyPlayer(robot_description(), pitch_description(), Policy.from_dict(tiny_file()))
    observation, percept = one_robot()
    speeds = player.step(observation, percept).wheel_speeds
    # tanh(2 + 1 - 1) and tanh(4 · 512/1023); 0.5 h0 - 0.25 h1 + 0.1 = 0.34097 of 0.3 m/s, and
    # -0.5 h0 + 2 h1 = 1.446, clipped to the top speed.
    np.testing.assert_allclose(speeds, [[0.10229172865782038, 0.3]], rtol=1e-12)
    features = player.features[0]
    assert features[PERCEPT_FEATURES.index("ball_width")] == 0.125
    assert features[PERCEPT_FEATURES.index("ir2")] == pytest.approx(512 / 1023)
    assert player.active is None
    player.reset()
    assert player.features is None
    with pytest.raises(InputError, match="the percept has 2 frames for 1 robots"):
        player.step(observation, Percept.from_labels(np.zeros((2, 64), dtype=np.int8)))
    with pytest.raises(InputError, match="policy must be a Policy; got dict"):
        PolicyPlayer(robot_description(), pitch_description(), tiny_file())  # type: ignore[arg-type]


def test_the_match_noise_is_seeded_and_bounded() -> None:
    from linescan.behaviour.policy import MATCH_NOISE

    assert MATCH_NOISE == 0.3
    observation, percept = one_robot()
    policy = Policy.from_dict(tiny_file())

    def speeds(seed: int) -> np.ndarray:
        player = PolicyPlayer(
            robot_description(), pitch_description(), policy, noise=0.3, seed=seed
        )
        first = player.step(observation, percept).wheel_speeds
        player.reset()  # the noise starts again with the match
        np.testing.assert_array_equal(player.step(observation, percept).wheel_speeds, first)
        return first

    # The mean (0.10229, 0.3) plus seeded noise of 0.3 of the top speed, clipped to it.
    np.testing.assert_allclose(speeds(0), [[0.11360744855622576, 0.28811056230378285]], rtol=1e-12)
    assert not np.array_equal(speeds(0), speeds(1))
    with pytest.raises(InputError, match="noise must be >= 0"):
        PolicyPlayer(robot_description(), pitch_description(), policy, noise=-0.1)
    with pytest.raises(InputError, match="seed"):
        PolicyPlayer(robot_description(), pitch_description(), policy, seed=-1)


def test_relu_and_a_saved_file_read_back_to_the_byte(tmp_path: Path) -> None:
    data = tiny_file() | {"activation": "relu"}
    policy = Policy.from_dict(data)
    path = tmp_path / "p.json"
    policy.save(path)
    again = load_policy(path)
    again.save(tmp_path / "q.json")
    assert path.read_bytes() == (tmp_path / "q.json").read_bytes()
    x = np.zeros((1, F))
    x[0, PERCEPT_FEATURES.index("ball_seen")] = 1.0
    # relu(2 - 1) = 1, relu(0) = 0: 0.5 + 0.1 and -0.5.
    np.testing.assert_allclose(again.act(x), [[0.6, -0.5]])


def changed(**kw: object) -> dict:
    return tiny_file() | kw


def layer(weight: object, bias: object) -> dict:
    return {"weight": weight, "bias": bias}


BAD_FILES = [
    ([1, 2], r"is not a policy file \(a JSON object\)"),
    (changed(format="linescan-model/3"), r"has format 'linescan-model/3', not 'linescan-policy/1'"),
    (changed(code="import os"), r"holds unknown keys \['code'\]"),
    ({k: v for k, v in tiny_file().items() if k != "layers"}, r"lacks \['layers'\]"),
    (changed(observe="scanline"), r"trained on observe='scanline'; a player needs 'percept'"),
    (changed(perceive="fuzzy"), r"perceive must be one of best, truth; got 'fuzzy'"),
    (changed(features=list(PERCEPT_FEATURES[:-1])), r"features are not this linescan's"),
    (changed(features=list(reversed(PERCEPT_FEATURES))), r"observation layout \(30 names"),
    (changed(activation="eval"), r"activation must be one of tanh, relu; got 'eval'"),
    (changed(layers=[]), r"layers must be a non-empty list"),
    (changed(layers={"weight": 1}), r"layers must be a non-empty list"),
    (changed(layers=[layer([[0.0] * F] * 2, [0.0] * 2)] * 13), r"has 13 layers; at most 12"),
    (changed(layers=[[1.0]]), r"layers\[0\] must be an object of exactly 'weight' and 'bias'"),
    (changed(layers=[layer([[0.0] * F] * 3, [0.0] * 3)]), r"layers\[0\] must give the 2 wheel"),
    (changed(layers=[layer([[0.0] * F] * 129, [0.0] * 129), layer([[0.0] * 129] * 2, [0] * 2)]),
     r"layers\[0\] has 129 units; 1..128"),
    (changed(layers=[layer("weights", [0.0, 0.0])]),
     r"layers\[0\]\.weight must be an array of numbers"),
    (changed(layers=[layer([[0.0] * (F - 1)] * 2, [0.0] * 2)]),
     r"layers\[0\]\.weight must have shape \(2, 30\); got \(2, 29\)"),
    (changed(layers=[layer([[0.0] * F] * 2, [0.0] * 3)]),
     r"layers\[0\]\.bias must have shape \(2,\); got \(3,\)"),
    (changed(layers=[layer([["a"] * F] * 2, [0.0] * 2)]),
     r"layers\[0\]\.weight must be an array of numbers"),
    (changed(layers=[layer([[0.0] * F] * 2, [float("nan"), 0.0])]),
     r"layers\[0\]\.bias holds NaN or infinity"),
    (changed(layers=[layer([[1e7] * F] * 2, [0.0] * 2)]),
     r"layers\[0\]\.weight holds a value beyond ±1e\+06"),
]  # fmt: skip


@pytest.mark.parametrize(("data", "message"), BAD_FILES)
def test_every_bad_policy_file_is_one_clear_error(
    tmp_path: Path, data: object, message: str
) -> None:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(DataFileError, match=message) as caught:
        load_policy(path)
    assert str(path) in str(caught.value)


def test_unreadable_policy_files(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(DataFileError, match="does not exist"):
        load_policy(tmp_path / "none.json")
    (tmp_path / "text.json").write_text("{not json")
    with pytest.raises(DataFileError, match="is not JSON"):
        load_policy(tmp_path / "text.json")
    import linescan.files

    (tmp_path / "big.json").write_text(json.dumps(tiny_file()))
    monkeypatch.setattr(
        linescan.files, "LIMITS", replace(linescan.files.LIMITS, max_model_bytes=99)
    )
    with pytest.raises(DataFileError, match=r"is larger than 99 bytes .*max_model_bytes"):
        load_policy(tmp_path / "big.json")


def test_the_file_keys_are_pinned() -> None:
    assert POLICY_FORMAT == "linescan-policy/1"
    assert sorted(POLICY_KEYS) == [
        "activation",
        "features",
        "format",
        "layers",
        "linescan_version",
        "observe",
        "perceive",
    ]


def test_the_shipped_policy_loads_and_plays_a_match() -> None:
    from linescan.play.match import conditions_for, play_matches

    policy = load_shipped_policy()
    assert policy.perceive == "best" and policy.weights[0].shape[1] == F
    condition = conditions_for("pixelnet-sim")["policy"]
    assert condition.policy and condition.method == "pixelnet-sim"
    result = play_matches(condition, 4, 20.0, seed=0)
    # Four seeded 20-s episodes of the shipped policy (docs/learning.md: the 120-s study).
    np.testing.assert_array_equal(result.goals, [1, 3, 0, 3])
    np.testing.assert_array_equal(result.own_goals, [0, 0, 0, 0])
    np.testing.assert_allclose(result.first_goal, [20.0, 6.5, np.nan, 5.3])
    # A policy runs no named behaviour.
    np.testing.assert_array_equal(result.behaviour_share, 0.0)


def test_training_needs_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    from linescan.training.ppo import require_rl

    monkeypatch.setitem(sys.modules, "stable_baselines3", None)
    with pytest.raises(InputError, match=r"needs the \[rl\] extra .*download\.pytorch\.org"):
        require_rl()


def test_learn_config_bounds() -> None:
    from linescan.training.ppo import LearnConfig, train_ppo

    with pytest.raises(InputError, match=r"LearnConfig\.steps"):
        LearnConfig(steps=0)
    with pytest.raises(InputError, match=r"batch_size \(4096\) must not exceed .* = 2048\)"):
        LearnConfig(envs=16, rollout=128, batch_size=4096)
    with pytest.raises(InputError, match="config must be a LearnConfig; got dict"):
        train_ppo(lambda i: None, {})  # type: ignore[arg-type]


def test_learn_without_the_extra_is_one_line(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    from linescan.cli import main

    monkeypatch.setitem(sys.modules, "stable_baselines3", None)
    assert main(["learn", "--out", str(tmp_path / "p.json"), "--steps", "10"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "[rl] extra" in err
    assert main(["learn", "--out", str(tmp_path / "p.txt")]) == 2
    assert "--out must end in .json" in capsys.readouterr().err


def tiny_training(tmp_path: Path, name: str, processes: int = 1) -> tuple[bytes, object]:
    from linescan.cli.learn import make_env
    from linescan.env import EnvSpec, RewardSpec
    from linescan.training.ppo import LearnConfig, train_ppo

    config = LearnConfig(steps=256, envs=4, processes=processes, rollout=32, batch_size=64)
    spec = EnvSpec(time_limit=1.0, reward=RewardSpec(move=5.0))

    def factory(index: int) -> object:
        return make_env(index, 4, "truth", spec)

    if processes > 1:
        import functools

        factory = functools.partial(make_env, num_envs=4, perceive="truth", spec=spec)
    result = train_ppo(factory, config, perceive="truth", quiet=True)
    result.policy.save(tmp_path / name)
    return (tmp_path / name).read_bytes(), result


def test_ppo_trains_batched_and_the_same_seed_gives_the_same_file(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    first, result = tiny_training(tmp_path, "a.json")
    again, _ = tiny_training(tmp_path, "b.json")
    assert first == again
    # Two rollouts of 4 × 32 steps; 1-s episodes (20 steps) end in each.
    np.testing.assert_array_equal(result.curve_steps, [128, 256])
    assert np.all(np.isfinite(result.curve_return))
    policy = load_policy(tmp_path / "a.json")
    assert policy.perceive == "truth"
    assert [w.shape for w in policy.weights] == [(64, F), (64, 64), (2, 64)]


def test_ppo_on_two_processes(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    _, result = tiny_training(tmp_path, "c.json", processes=2)
    np.testing.assert_array_equal(result.curve_steps, [256])


def test_the_adapter_tells_sb3_of_a_truncation() -> None:
    pytest.importorskip("stable_baselines3")
    from linescan.env import EnvSpec, KheperaSotVectorEnv
    from linescan.training.sb3_vec import BatchedVecEnv

    venv = BatchedVecEnv(KheperaSotVectorEnv(2, observe="percept", spec=EnvSpec(0.1)), seed=1)
    obs = venv.reset()
    assert obs.shape == (2, F) and obs.dtype == np.float32
    for step in range(3):
        venv.step_async(np.zeros((2, 2)))
        obs, _, done, infos = venv.step_wait()
        # Two steps to the limit; the third is the new episode's first (reward 0).
        assert list(done) == [step == 1] * 2
        if step == 1:
            assert infos[0]["TimeLimit.truncated"]
            np.testing.assert_array_equal(infos[0]["terminal_observation"], obs[0])
    assert [scored for _, scored in venv.pop_finished()] == [False, False]
    assert venv.pop_finished() == []
    assert venv.get_attr("num_envs") == [2, 2] and venv.env_is_wrapped(object, 0) == [False]


def test_the_training_bounds_are_pinned_and_checked() -> None:
    from linescan.env import KheperaSotVectorEnv
    from linescan.limits import LIMITS
    from linescan.training.ppo import LearnConfig

    assert (LIMITS.max_env_steps, LIMITS.max_envs, LIMITS.max_processes) == (
        100_000_000,
        4_096,
        64,
    )
    with pytest.raises(InputError, match=r"LearnConfig\.steps must be at most 100000000"):
        LearnConfig(steps=100_000_001)
    with pytest.raises(InputError, match=r"LearnConfig\.processes must be at most 64"):
        LearnConfig(processes=65)
    with pytest.raises(InputError, match=r"num_envs must be at most 4096"):
        KheperaSotVectorEnv(4097)
