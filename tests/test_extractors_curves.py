"""PatchStateExtractor (shapes, gradients, validation, a PPO smoke run) and learning-curve plots."""

from __future__ import annotations

import math
import os
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import navrl
from navrl.agents.extractors import PatchStateExtractor
from navrl.viz.curves import plot_runs, read_progress

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _space(patch_shape: tuple[int, ...] = (1, 32, 32), **extra: gym.Space) -> gym.spaces.Dict:
    state = gym.spaces.Box(-np.pi, np.pi, (6,), np.float32)
    return gym.spaces.Dict({"state": state, "patch": gym.spaces.Box(-4.0, 4.0, patch_shape, np.float32), **extra})


def _obs(space: gym.spaces.Dict, n: int, seed: int = 0) -> dict[str, th.Tensor]:
    rng = np.random.default_rng(seed)
    shapes = {k: tuple(s.shape or ()) for k, s in space.spaces.items()}
    return {k: th.as_tensor(rng.uniform(-4, 4, (n, *shape)).astype(np.float32)) for k, shape in shapes.items()}


# -- extractor ---------------------------------------------------------------------------------


def test_output_shape_and_features_dim() -> None:
    ext = PatchStateExtractor(_space())
    assert ext.features_dim == 128
    out = ext(_obs(_space(), 5))
    assert out.shape == (5, 128)
    assert th.isfinite(out).all()

    ext = PatchStateExtractor(_space(), patch_features=32, state_features=16, channels=(8, 16, 32))
    assert ext.features_dim == 48
    assert ext(_obs(_space(), 3)).shape == (3, 48)


def test_matches_the_env_observation_space() -> None:
    env = navrl.make_vec("navrl/RoughTerrain-v0", num_envs=2, sensing="local-ahead")
    try:
        obs, _ = env.reset(seed=0)
        assert isinstance(obs, dict)
        ext = PatchStateExtractor(env.single_observation_space)
        out = ext({k: th.as_tensor(v) for k, v in obs.items()})
    finally:
        env.close()
    assert out.shape == (2, ext.features_dim)


def test_vector_keys_are_concatenated_and_patch_only_works() -> None:
    extra = gym.spaces.Box(0.0, 1.0, (2, 2), np.float32)
    ext = PatchStateExtractor(_space(goal=extra))
    assert ext.state_keys == ["goal", "state"]  # the Dict's (sorted) key order
    assert ext(_obs(_space(goal=extra), 4)).shape == (4, 128)

    patch_only = gym.spaces.Dict({"patch": gym.spaces.Box(-4, 4, (2, 24, 20), np.float32)})
    ext = PatchStateExtractor(patch_only)
    assert ext.features_dim == 64
    assert ext(_obs(patch_only, 2)).shape == (2, 64)


def test_patch_scale_multiplies_heights() -> None:
    space = _space()
    th.manual_seed(0)
    scaled = PatchStateExtractor(space, patch_scale=0.25)
    unscaled = PatchStateExtractor(space, patch_scale=1.0)
    unscaled.load_state_dict(scaled.state_dict())
    obs = _obs(space, 4)
    quarter = {**obs, "patch": obs["patch"] * 0.25}
    th.testing.assert_close(scaled(obs), unscaled(quarter))


def test_gradients_reach_every_parameter() -> None:
    ext = PatchStateExtractor(_space())
    ext(_obs(_space(), 16)).pow(2).sum().backward()
    for name, p in ext.named_parameters():
        assert p.grad is not None, name
        assert th.isfinite(p.grad).all(), name
        assert p.grad.abs().sum() > 0, name


@pytest.mark.parametrize(
    ("space", "kwargs", "match"),
    [
        (gym.spaces.Box(-1, 1, (6,), np.float32), {}, "needs a Dict observation space"),
        (_space(), {"patch_key": "heights"}, "no 'heights' entry"),
        (_space(patch_shape=(32, 32)), {}, "must be a 3-D Box"),
        (_space(patch_shape=(1, 8, 8)), {}, "at least 17 x 17 cells"),
        (_space(), {"patch_features": 0}, "patch_features must be a positive int"),
        (_space(), {"state_features": 2.5}, "state_features must be a positive int"),
        (_space(), {"patch_scale": 0.0}, "patch_scale must be a finite number > 0"),
        (_space(), {"patch_scale": math.nan}, "patch_scale must be a finite number > 0"),
        (_space(), {"channels": (8, 16)}, "channels must be 3 positive int"),
    ],
)
def test_bad_arguments_raise_value_error(space: gym.Space, kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        PatchStateExtractor(space, **kwargs)  # type: ignore[arg-type]


def test_ppo_smoke_run_on_local_ahead() -> None:
    from stable_baselines3 import PPO

    threads = th.get_num_threads()
    th.set_num_threads(1)
    try:
        env = navrl.make_sb3_vec("navrl/RoughTerrain-v0", num_envs=16, sensing="local-ahead")
        env.seed(0)
        model = PPO(
            "MultiInputPolicy",
            env,
            n_steps=32,
            batch_size=256,
            n_epochs=1,
            policy_kwargs={"features_extractor_class": PatchStateExtractor},
            seed=0,
            device="cpu",
        )
        model.learn(total_timesteps=512)
        assert model.num_timesteps >= 512
        assert isinstance(model.policy.features_extractor, PatchStateExtractor)
        actions, _ = model.predict(env.reset(), deterministic=True)
        assert actions.shape == (16,)
        assert env.action_space.contains(int(actions[0]))
        env.close()
    finally:
        th.set_num_threads(threads)


# -- learning curves ---------------------------------------------------------------------------

# SB3's CSV logger: keys appear as they are first logged; a key missing from a dump is empty.
PPO_CSV = """\
time/total_timesteps,rollout/ep_rew_mean,rollout/success_rate,train/loss,train/value_loss,eval/success_rate
4096,,,,,
8192,-3.0,0.0,1.5,2.0,
8192,,,,,0.1
12288,1.0,0.2,1.1,1.6,
16384,4.5,0.35,,1.2,
16384,,,,,0.4
20480,8.0,0.5,0.6,0.9,
"""
SAC_CSV = """\
time/total_timesteps,rollout/ep_rew_mean,train/critic_loss,train/actor_loss
1000,-5.0,,
2000,-2.0,3.0,-1.0
3000,,2.5,-1.5
4000,6.0,1.0,-2.0
"""


def _run(root: Path, name: str, text: str) -> Path:
    folder = root / name
    folder.mkdir()
    (folder / "progress.csv").write_text(text)
    return folder


def test_read_progress_turns_empty_cells_into_nan(tmp_path: Path) -> None:
    cols = read_progress(_run(tmp_path, "ppo", PPO_CSV))
    np.testing.assert_array_equal(cols["time/total_timesteps"], [4096, 8192, 8192, 12288, 16384, 16384, 20480])
    np.testing.assert_array_equal(np.isnan(cols["eval/success_rate"]), [1, 1, 0, 1, 1, 0, 1])
    assert cols["train/loss"][4] != cols["train/loss"][4]  # NaN


def test_plot_runs_writes_a_png(tmp_path: Path) -> None:
    runs = [_run(tmp_path, "ppo_seed0", PPO_CSV), _run(tmp_path, "sac_seed0", SAC_CSV)]
    out = plot_runs(runs, tmp_path / "figs" / "curves.png")
    assert out == tmp_path / "figs" / "curves.png"
    data = out.read_bytes()
    assert data.startswith(PNG_SIGNATURE)
    assert len(data) > 10_000
    assert [p.name for p in out.parent.iterdir()] == ["curves.png"]  # no temporary file left behind
    if os.environ.get("NAVRL_KEEP_PLOTS"):
        (Path(os.environ["NAVRL_KEEP_PLOTS"]) / "curves.png").write_bytes(data)

    labelled = plot_runs(runs, tmp_path / "labelled.svg", labels=["PPO", "SAC"], title="RoughTerrain-v0")
    svg = labelled.read_bytes()  # matplotlib's SVG keeps each text as a comment beside its glyphs
    for text in (b"PPO (rollout)", b"PPO (eval)", b"PPO (loss)", b"SAC (critic_loss)", b"RoughTerrain-v0"):
        assert text in svg, text
    assert b"SAC (rollout)" not in svg  # SAC logged no success rate: no empty legend entry


def test_plot_runs_errors(tmp_path: Path) -> None:
    good = _run(tmp_path, "good", PPO_CSV)
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ValueError, match="no training log"):
        plot_runs([good, empty], tmp_path / "x.png")
    no_steps = _run(tmp_path, "no_steps", "rollout/ep_rew_mean,train/loss\n1.0,2.0\n")
    with pytest.raises(ValueError, match="no 'time/total_timesteps' column"):
        plot_runs([no_steps], tmp_path / "x.png")
    blank = _run(tmp_path, "blank", "")
    with pytest.raises(ValueError, match="no 'time/total_timesteps' column"):
        plot_runs([blank], tmp_path / "x.png")
    with pytest.raises(ValueError, match="2 labels for 1 run folders"):
        plot_runs([good], tmp_path / "x.png", labels=["a", "b"])
    with pytest.raises(ValueError, match="at least one run folder"):
        plot_runs([], tmp_path / "x.png")
    assert not (tmp_path / "x.png").exists()


def test_coarse_layout_and_bad_layout():
    import gymnasium as gym
    import numpy as np
    import pytest
    import torch as th

    from navrl.agents.extractors import PatchStateExtractor

    space = gym.spaces.Dict(
        {"patch": gym.spaces.Box(-4, 4, (1, 32, 32), np.float32), "state": gym.spaces.Box(-1, 1, (6,), np.float32)}
    )
    extractor = PatchStateExtractor(space, layout="coarse", channels=(8, 16, 16))
    out = extractor({"patch": th.zeros(5, 1, 32, 32), "state": th.zeros(5, 6)})
    assert out.shape == (5, extractor.features_dim) == (5, 128)
    assert extractor.patch_net[0][4].out_channels == 16  # third conv's width
    with pytest.raises(ValueError, match=r"layout must be one of 'fine', 'coarse', 'patchify'; got 'deep'"):
        PatchStateExtractor(space, layout="deep")
    patchify = PatchStateExtractor(space, layout="patchify")  # one k4 s4 conv, default width 8
    assert [m.kernel_size for m in patchify.patch_net[0] if isinstance(m, th.nn.Conv2d)] == [(4, 4)]
    assert patchify({"patch": th.zeros(5, 1, 32, 32), "state": th.zeros(5, 6)}).shape == (5, 128)
    with pytest.raises(ValueError, match=r"channels must be 1 positive int\(s\).*'patchify'; got \(8, 16\)"):
        PatchStateExtractor(space, layout="patchify", channels=(8, 16))
    small = gym.spaces.Dict({"patch": gym.spaces.Box(-4, 4, (1, 3, 3), np.float32)})
    with pytest.raises(ValueError, match=r"at least 4 x 4 cells for the 'patchify' CNN; got 3 x 3"):
        PatchStateExtractor(small, layout="patchify")


def test_reused_rollout_buffer_gives_sb3s_samples():
    import gymnasium as gym
    import numpy as np
    import torch as th
    from stable_baselines3.common.buffers import DictRolloutBuffer

    from navrl.agents.buffers import ReusedDictRolloutBuffer

    space = gym.spaces.Dict(
        {"patch": gym.spaces.Box(-4, 4, (1, 8, 8), np.float32), "state": gym.spaces.Box(-1, 1, (3,), np.float32)}
    )
    buffers = [
        cls(4, space, gym.spaces.Discrete(3), "cpu", gae_lambda=0.9, gamma=0.99, n_envs=5)
        for cls in (DictRolloutBuffer, ReusedDictRolloutBuffer)
    ]
    rng = np.random.default_rng(0)
    for rollout in range(3):  # several rollouts: the reused memory must not leak old data
        for b in buffers:
            b.reset()
        for _ in range(4):
            obs = {k: rng.normal(size=(5, *s.shape)).astype(np.float32) for k, s in space.spaces.items()}
            step = (
                rng.integers(0, 3, 5),
                rng.normal(size=5).astype(np.float32),
                rng.random(5) < 0.2,
                th.tensor(rng.normal(size=(5, 1)), dtype=th.float32),
                th.tensor(rng.normal(size=5), dtype=th.float32),
            )
            for b in buffers:
                b.add(obs, *step)
        for b in buffers:
            b.compute_returns_and_advantage(th.zeros(5, 1), np.zeros(5, bool))
        samples = []
        for b in buffers:
            np.random.seed(rollout)  # noqa: NPY002  (SB3 shuffles with the global numpy generator)
            samples.append([s for _epoch in range(2) for s in b.get(7)])
        for ours, theirs in zip(*samples, strict=True):
            for key in space.spaces:
                assert th.equal(ours.observations[key], theirs.observations[key])
            for field in ("actions", "old_values", "old_log_prob", "advantages", "returns"):
                assert th.equal(getattr(ours, field), getattr(theirs, field))
    reused = buffers[1]
    assert all(np.shares_memory(reused.observations[k], reused._flat[k]) for k in reused._flat)  # no new copies
    reused.reset()
    assert all(reused.observations[k] is reused._steps[k] for k in reused._steps)
