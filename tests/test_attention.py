"""Seed 000's self-attention: the extractor modules, and the picture of attention along an episode."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3.common.torch_layers import FlattenExtractor

import navrl
from navrl.agents.extractors import PatchStateExtractor, StateAttentionExtractor
from navrl.eval.attention import attention_on_steep_share, upsample_attention

th.set_num_threads(1)

SPACE = gym.spaces.Dict(
    {
        "patch": gym.spaces.Box(-4.0, 4.0, (1, 32, 32), np.float32),
        "state": gym.spaces.Box(-4.0, 4.0, (6,), np.float32),
    }
)
PATCHIFY = {"layout": "patchify", "channels": [4]}


def _obs(batch: int = 5, seed: int = 0) -> dict[str, th.Tensor]:
    g = th.Generator().manual_seed(seed)
    return {"patch": th.randn(batch, 1, 32, 32, generator=g), "state": th.rand(batch, 6, generator=g)}


@pytest.mark.parametrize("layout", ["patchify", "fine", "coarse"])
def test_attention_weights_are_a_softmax_and_gates(layout: str) -> None:
    th.manual_seed(0)
    ex = PatchStateExtractor(SPACE, layout=layout, attention=True)
    out = ex(_obs())
    assert out.shape == (5, ex.features_dim)
    cells = {"patchify": (8, 8), "fine": (2, 2), "coarse": (4, 4)}[layout]
    patch, state = ex.last_attention["patch"], ex.last_attention["state"]
    assert patch.shape == (5, *cells) and state.shape == (5, 6)
    assert not patch.requires_grad and patch.device.type == "cpu"
    assert (patch >= 0).all()
    th.testing.assert_close(patch.sum(dim=(1, 2)), th.ones(5))
    assert ((state > 0) & (state < 1)).all()


def test_uniform_attention_equals_the_plain_extractor() -> None:
    th.manual_seed(1)
    ex = PatchStateExtractor(SPACE, **PATCHIFY, attention=True)
    with th.no_grad():
        ex.patch_attention.logits.weight.zero_()
        ex.patch_attention.logits.bias.fill_(0.3)
        ex.state_attention.net[2].weight.zero_()
        ex.state_attention.net[2].bias.fill_(100.0)  # sigmoid -> 1: the state passes unchanged
    plain = PatchStateExtractor(SPACE, **PATCHIFY)
    plain.load_state_dict({k: v for k, v in ex.state_dict().items() if "attention" not in k})
    obs = _obs()
    out = ex(obs)
    th.testing.assert_close(ex.last_attention["patch"], th.full((5, 8, 8), 1 / 64))
    th.testing.assert_close(out, plain(obs))
    assert plain.last_attention == {}
    # the attention is not a no-op once its conv has weights
    ex.patch_attention.logits.weight.data.normal_()
    assert not th.allclose(ex(obs), plain(obs))


def test_attention_false_keeps_the_old_parameters() -> None:
    th.manual_seed(2)
    old = PatchStateExtractor(SPACE, **PATCHIFY)
    th.manual_seed(2)
    with_attention = PatchStateExtractor(SPACE, **PATCHIFY, attention=True)
    th.manual_seed(2)
    without = PatchStateExtractor(SPACE, **PATCHIFY, attention=False)
    assert list(without.state_dict()) == list(old.state_dict())
    assert not hasattr(without, "patch_attention") and not hasattr(without, "state_attention")
    assert all(th.equal(v, without.state_dict()[k]) for k, v in old.state_dict().items())
    # the attention modules come last: the base layers draw the same initial weights
    assert all(th.equal(v, with_attention.state_dict()[k]) for k, v in old.state_dict().items())
    assert {k.split(".")[0] for k in with_attention.state_dict()} == {
        "patch_net",
        "state_net",
        "patch_attention",
        "state_attention",
    }


def test_new_attention_starts_as_the_network_without_it() -> None:
    """The attention outputs start at zero: uniform softmax, and gates of ``scale / 2``."""
    th.manual_seed(3)
    plain = PatchStateExtractor(SPACE, **PATCHIFY)
    th.manual_seed(3)
    ex = PatchStateExtractor(SPACE, **PATCHIFY, attention=True, attention_gate_scale=2.0)
    obs = _obs()
    th.testing.assert_close(ex(obs), plain(obs))
    th.testing.assert_close(ex.last_attention["patch"], th.full((5, 8, 8), 1 / 64))
    th.testing.assert_close(ex.last_attention["state"], th.ones(5, 6))
    box = gym.spaces.Box(-1.0, 1.0, (6,), np.float32)
    x = th.rand(4, 6)
    th.testing.assert_close(StateAttentionExtractor(box, gate_scale=2.0)(x), x)
    th.testing.assert_close(StateAttentionExtractor(box)(x), x / 2)  # the seed's plain sigmoid halves at first
    # trained gates reach (0, scale)
    wide = StateAttentionExtractor(box, gate_scale=2.0)
    wide.state_attention.net[2].bias.data.fill_(5.0)
    wide(x)
    assert ((wide.last_attention["state"] > 1.9) & (wide.last_attention["state"] < 2.0)).all()


def test_state_attention_extractor() -> None:
    box = gym.spaces.Box(-1.0, 1.0, (6,), np.float32)
    x = th.rand(4, 6)
    plain = StateAttentionExtractor(box, attention=False)
    assert plain.features_dim == FlattenExtractor(box).features_dim == 6
    th.testing.assert_close(plain(x), FlattenExtractor(box)(x))
    assert list(plain.state_dict()) == [] and plain.last_attention == {}
    ex = StateAttentionExtractor(box, hidden=8)
    ex.state_attention.net[2].weight.data.normal_()  # trained-like gates, not the initial 0.5
    out = ex(x)
    gates = ex.last_attention["state"]
    assert gates.shape == (4, 6) and ((gates > 0) & (gates < 1)).all()
    th.testing.assert_close(out, x * gates)
    assert ex.state_attention.net[0].out_features == 8


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: StateAttentionExtractor(SPACE), "Box observation space"),
        (lambda: StateAttentionExtractor(gym.spaces.Box(0, 1, (3,)), hidden=0), "hidden"),
        (lambda: StateAttentionExtractor(gym.spaces.Box(0, 1, (3,)), attention="yes"), "attention"),
        (lambda: PatchStateExtractor(SPACE, attention=1), "attention"),
        (lambda: PatchStateExtractor(SPACE, attention=True, attention_hidden=-3), "attention_hidden"),
        (lambda: PatchStateExtractor(SPACE, attention=True, attention_gate_scale=0), "attention_gate_scale"),
        (lambda: StateAttentionExtractor(gym.spaces.Box(0, 1, (3,)), gate_scale=float("nan")), "gate_scale"),
    ],
)
def test_bad_arguments(make, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make()


def test_steep_share_measures_attention_on_high_gradients() -> None:
    patch = np.zeros((32, 32))
    patch[:, 24:] = np.arange(8) * 0.5  # a ramp on the right quarter, flat elsewhere
    on_ramp = np.zeros((8, 8))
    on_ramp[:, 6:] = 1 / 16
    uniform = np.full((8, 8), 1 / 64)
    assert upsample_attention(on_ramp, (32, 32)).sum() == pytest.approx(1.0)
    share = attention_on_steep_share(np.stack([patch, patch]), np.stack([on_ramp, uniform]))
    # the 205 steepest pixels all lie on the ramp's 256 pixels, each holding 1/256 of the attention
    assert share[0] == pytest.approx(round(0.2 * 1024) / 256)
    assert share[1] == pytest.approx(round(0.2 * 1024) / 1024)
    with pytest.raises(ValueError, match="share"):
        attention_on_steep_share(patch, uniform, share=1.5)


def test_picture_of_a_trained_agent(tmp_path) -> None:
    from stable_baselines3 import PPO

    from navrl.agents.agent_file import AgentPolicy, save_agent
    from navrl.eval.attention import plot_attention, record_attention

    venv = navrl.make_sb3_vec("navrl/RoughTerrain-v0", num_envs=8, sensing="local-ahead")
    model = PPO(
        "MultiInputPolicy",
        venv,
        n_steps=16,
        batch_size=64,
        n_epochs=2,
        seed=0,
        device="cpu",
        policy_kwargs={
            "features_extractor_class": PatchStateExtractor,
            "features_extractor_kwargs": {**PATCHIFY, "attention": True},
        },
    )
    model.learn(256)
    meta = {
        "env_id": "navrl/RoughTerrain-v0",
        "sensing": "local-ahead",
        "algo": "ppo",
        "observation_space": str(venv.observation_space),
        "timesteps": 256,
    }
    agent = AgentPolicy(save_agent(model, tmp_path / "att.zip", meta))

    episode = record_attention(agent, "rough-terrain-100", case=0, max_steps=60)
    assert 1 <= episode.steps <= 60 and episode.poses.shape == (episode.steps + 1, 3)
    assert episode.patch.shape == (episode.steps, 32, 32)
    assert episode.patch_attention.shape == (episode.steps, 8, 8)
    np.testing.assert_allclose(episode.patch_attention.sum(axis=(1, 2)), 1.0, rtol=1e-5)
    assert episode.state_attention.shape == (episode.steps, 6)
    assert episode.state_labels == ("roll", "pitch", "goal angle", "forward ok", "right ok", "left ok")
    assert np.ptp(episode.patch_attention, axis=0).max() > 0  # the attention follows the terrain
    assert np.ptp(episode.state_attention, axis=0).max() > 0

    png = plot_attention(episode, tmp_path / "attention.png", snapshots=4)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    records = np.load(png.with_suffix(".npz"))
    np.testing.assert_array_equal(records["patch_attention"], episode.patch_attention)
    assert records["steep_attention"].shape == (episode.steps,)


def test_agent_without_attention_is_refused(tmp_path) -> None:
    from stable_baselines3 import PPO

    from navrl.agents.agent_file import AgentPolicy
    from navrl.eval.attention import plot_attention, record_attention

    venv = navrl.make_sb3_vec("navrl/RoughTerrain-v0", num_envs=2, sensing="zero")
    meta = {"env_id": "navrl/RoughTerrain-v0", "sensing": "zero", "algo": "ppo"}
    meta["observation_space"] = str(venv.observation_space)
    agent = AgentPolicy.from_model(PPO("MlpPolicy", venv, n_steps=8, batch_size=16, device="cpu"), meta)
    with pytest.raises(ValueError, match="no attention"):
        record_attention(agent, "rough-terrain-100", case=0, max_steps=5)
    ppo = PPO(
        "MlpPolicy",
        venv,
        n_steps=8,
        batch_size=16,
        device="cpu",
        policy_kwargs={"features_extractor_class": StateAttentionExtractor},
    )
    episode = record_attention(AgentPolicy.from_model(ppo, meta), "rough-terrain-100", case=3, max_steps=5)
    assert episode.patch is None and episode.state_attention.shape == (episode.steps, 3)
    assert episode.state_labels == ("roll", "pitch", "goal angle")
    png = plot_attention(episode, tmp_path / "zero.png", save_records=False)
    assert png.read_bytes()[:4] == b"\x89PNG" and not png.with_suffix(".npz").exists()
