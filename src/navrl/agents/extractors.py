"""Feature extractors for Stable-Baselines3 policies on navrl's observation spaces.

``PatchStateExtractor`` reads the ``Dict`` observations of the local sensing modes: a small CNN
for the elevation patch (metric heights [m], float, not a uint8 image) and a one-layer MLP for
every other key, concatenated. SB3's ``CombinedExtractor`` would flatten the float patch into
1,024 inputs (it takes only uint8 images to be images), and its ``NatureCNN`` is an Atari network
sized for 84 x 84 frames: on this CPU the learner, not the env, sets the pace (DESIGN.md, "Speed
facts"), so the encoder is sized to a 32 x 32 input.

Use with ``PPO("MultiInputPolicy", env, policy_kwargs={"features_extractor_class": PatchStateExtractor})``.

``ImageStackExtractor`` reads observations made only of images and map crops (``navrl/IndoorExplore-v0``:
depth, semantics, map): one patch-embedding CNN per entry, concatenated.

Self-attention (seed 000, "self-attention modules"), off by default: ``attention=True`` adds
:class:`SpatialAttention` on the patch CNN's last feature map ("1 x 1 convolution added before
softmax") and :class:`StateAttention` on the state vector ("FC layer -> tanh -> FC layer ->
sigmoid"); both multiply their weights element-wise into their input. ``StateAttentionExtractor``
does the latter for the ``Box`` observations of ``zero`` and ``immediate`` sensing. Each extractor
keeps the weights of its latest forward pass in ``last_attention``, which
:mod:`navrl.eval.attention` draws along an episode.
"""

from __future__ import annotations

import math
from typing import cast

import gymnasium as gym
import torch as th
from stable_baselines3.common.preprocessing import get_flattened_obs_dim
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.type_aliases import TensorDict
from torch import nn

LAYOUTS = {
    "fine": ((5, 2), (3, 2), (3, 2)),  # 32 x 32 -> 14 -> 6 -> 2
    "coarse": ((4, 4), (3, 1), (3, 1)),  # 32 x 32 -> 8 -> 6 -> 4: one 0.4 m cell per first-layer output
    "patchify": ((4, 4),),  # 32 x 32 -> 8: each 4 x 4 block embedded on its own, then the Linear
}
"""(kernel, stride) of the convolutions, one entry per layer; ``channels`` gives one width per layer.
``coarse`` computes ~3x fewer first-layer outputs than ``fine``: PPO on local-ahead trained at
8.3k steps/s and reached 86 % on rough-terrain-100 after 1 M steps (issue 4 note); ``fine`` with
channels (8, 16, 32) reached the same 86 % at 4.9k steps/s. ``patchify`` (one convolution whose
stride is its kernel, i.e. a patch embedding) trains ~3x faster again than ``coarse``: its
backward pass is one small matrix product, where 3 x 3 convolutions with 8-16 channels run far
below the CPU's matrix speed."""
DEFAULT_CHANNELS = {"fine": (16, 32, 32), "coarse": (8, 16, 16), "patchify": (8,)}


def _min_cells(layers: tuple[tuple[int, int], ...]) -> int:
    """Smallest patch side [cells] that leaves at least one output cell after ``layers``."""
    cells = 1
    for kernel, stride in reversed(layers):
        cells = (cells - 1) * stride + kernel
    return cells


class SpatialAttention(nn.Module):
    """Softmax attention over the cells of a feature map (seed 000: "1 x 1 convolution added before softmax").

    A 1 x 1 convolution (C -> 1) gives one logit per cell; the softmax over all ``h * w`` cells gives
    weights (B, h, w) that are >= 0 and sum to 1 per sample. :meth:`forward` returns the weights;
    the caller multiplies them into the map. The convolution starts at zero, so a new module
    attends uniformly: it starts as the network without attention and learns where to look.
    """

    def __init__(self, channels: int) -> None:
        super().__init__()
        self.logits = nn.Conv2d(channels, 1, kernel_size=1)
        for parameter in self.logits.parameters():
            nn.init.zeros_(parameter)

    def forward(self, features: th.Tensor) -> th.Tensor:
        logits = self.logits(features).flatten(start_dim=1)  # (B, h * w)
        return th.softmax(logits, dim=1).view(features.shape[0], *features.shape[2:])


class StateAttention(nn.Module):
    """Per-entry gates of a vector, ``scale * sigmoid(FC(tanh(FC(x))))`` (seed 000, non-spatial attention).

    ``forward(x)`` returns weights of ``x``'s shape (B, d) in (0, ``scale``); the caller multiplies
    them in. The last FC starts at zero, so a new module gates every entry by ``scale / 2``:
    ``scale=1`` is the seed's plain sigmoid (every input halved at the start); ``scale=2`` starts as
    the identity, as :class:`SpatialAttention` does, so attention begins as the network without it.
    """

    def __init__(self, dim: int, hidden: int = 32, scale: float = 1.0) -> None:
        super().__init__()
        self.scale = float(scale)
        first, last = nn.Linear(dim, hidden), nn.Linear(hidden, dim)  # drawn in this order, as before
        for parameter in last.parameters():
            nn.init.zeros_(parameter)
        self.net = nn.Sequential(first, nn.Tanh(), last, nn.Sigmoid())

    def forward(self, state: th.Tensor) -> th.Tensor:
        return self.scale * self.net(state)


def _check_attention_args(
    name: str, attention: object, hidden: object, hidden_arg: str, gate_scale: object, gate_arg: str
) -> None:
    if not isinstance(attention, bool):
        raise ValueError(f"{name}.attention must be True or False; got {attention!r}")
    if not isinstance(hidden, int) or isinstance(hidden, bool) or hidden < 1:
        raise ValueError(f"{name}.{hidden_arg} must be a positive int; got {hidden!r}")
    if (
        not isinstance(gate_scale, (int, float))
        or isinstance(gate_scale, bool)
        or not (math.isfinite(gate_scale) and gate_scale > 0)
    ):
        raise ValueError(f"{name}.{gate_arg} must be a finite number > 0; got {gate_scale!r}")


class PatchStateExtractor(BaseFeaturesExtractor):
    """CNN over the ``patch_key`` entry (C, H, W) plus MLP over the other entries, concatenated.

    Patch: ``patch * patch_scale`` (0.25: the patch's +-4 m maps to +-1), then convolutions with
    ReLU, ``layout="fine"`` (default): conv 16 k5 s2, conv 32 k3 s2, conv 32 k3 s2
    (32 x 32 -> 14 -> 6 -> 2 cells), ``layout="coarse"``: k4 s4, k3 s1, k3 s1 (-> 8 -> 6 -> 4), or
    ``layout="patchify"``: one conv k4 s4 (-> 8 x 8); ``channels`` sets one width per convolution
    (default: the layout's :data:`DEFAULT_CHANNELS`); flatten,
    Linear to ``patch_features``, ReLU. Other keys, in the space's (sorted) key order: flattened
    (after SB3's preprocessing: one-hot for discrete entries), concatenated, Linear to
    ``state_features``, ReLU — the policy's own ``net_arch`` adds depth after this. ``features_dim``
    is ``patch_features + state_features`` (only ``patch_features`` when the patch is the only key).

    ``attention=True`` (seed 000's self-attention modules) adds two submodules; with the default
    ``False`` neither exists and the parameters and outputs are those of the plain extractor (agents
    saved before attention existed load unchanged). ``patch_attention`` (:class:`SpatialAttention`)
    acts on the feature map of the last convolution, after its ReLU (for ``layout="patchify"`` the
    8 x 8 map of 4 x 4-cell blocks: the features encode slopes, where a 1 x 1 convolution on the
    raw heights could only attend by height): softmax weights (B, h, w) summing to 1 over the
    ``h * w`` cells, and the map is multiplied element-wise by ``weights * (h * w)``, so uniform
    attention (every weight ``1 / (h * w)``) leaves it unchanged. ``state_attention``
    (:class:`StateAttention`, ``attention_hidden`` units, gates in (0, ``attention_gate_scale``))
    multiplies the concatenated state vector by its sigmoid weights before ``state_net``.

    ``last_attention``: the weights of the latest :meth:`forward` (detached, on the CPU) —
    ``"patch"`` (B, h, w) softmax weights and ``"state"`` (B, d) sigmoid weights, the latter only
    when there are state keys; empty when ``attention=False``.
    """

    def __init__(
        self,
        observation_space: gym.Space,
        patch_key: str = "patch",
        patch_features: int = 64,
        state_features: int = 64,
        patch_scale: float = 0.25,
        channels: tuple[int, ...] | None = None,
        layout: str = "fine",
        attention: bool = False,
        attention_hidden: int = 32,
        attention_gate_scale: float = 1.0,
    ) -> None:
        name = type(self).__name__
        if not isinstance(observation_space, gym.spaces.Dict):
            raise ValueError(
                f"{name} needs a Dict observation space with a {patch_key!r} entry; got "
                f"{type(observation_space).__name__} (use MlpPolicy / FlattenExtractor for a Box)"
            )
        if patch_key not in observation_space.spaces:
            raise ValueError(
                f"{name}: observation space has no {patch_key!r} entry; its keys are "
                f"{list(observation_space.spaces)} (set patch_key=)"
            )
        patch_space = observation_space.spaces[patch_key]
        if not isinstance(patch_space, gym.spaces.Box) or len(patch_space.shape) != 3:
            raise ValueError(
                f"{name}: observation_space[{patch_key!r}] must be a 3-D Box (channels, height, width); "
                f"got {patch_space}"
            )
        if layout not in LAYOUTS:
            raise ValueError(f"{name}.layout must be one of {', '.join(map(repr, LAYOUTS))}; got {layout!r}")
        in_channels, height, width = patch_space.shape
        min_cells = _min_cells(LAYOUTS[layout])
        if min(height, width) < min_cells:
            raise ValueError(
                f"{name}: the patch must be at least {min_cells} x {min_cells} cells for the {layout!r} CNN; "
                f"got {height} x {width}"
            )
        for arg, value in (("patch_features", patch_features), ("state_features", state_features)):
            if not isinstance(value, int) or value < 1:
                raise ValueError(f"{name}.{arg} must be a positive int; got {value!r}")
        channels = DEFAULT_CHANNELS[layout] if channels is None else tuple(channels)  # a YAML list is fine too
        n_conv = len(LAYOUTS[layout])
        if len(channels) != n_conv or not all(isinstance(c, int) and c >= 1 for c in channels):
            raise ValueError(
                f"{name}.channels must be {n_conv} positive int(s), one per conv layer of layout {layout!r}; "
                f"got {channels!r}"
            )
        if not (math.isfinite(patch_scale) and patch_scale > 0):
            raise ValueError(f"{name}.patch_scale must be a finite number > 0; got {patch_scale!r}")
        _check_attention_args(
            name, attention, attention_hidden, "attention_hidden", attention_gate_scale, "attention_gate_scale"
        )

        state_keys = [k for k in observation_space.spaces if k != patch_key]
        state_dim = sum(get_flattened_obs_dim(observation_space.spaces[k]) for k in state_keys)
        super().__init__(observation_space, features_dim=patch_features + (state_features if state_keys else 0))
        self.patch_key = patch_key
        self.state_keys = state_keys
        self.patch_scale = float(patch_scale)

        layers: list[nn.Module] = []
        for c_in, c_out, (kernel, stride) in zip((in_channels, *channels[:-1]), channels, LAYOUTS[layout], strict=True):
            layers += [nn.Conv2d(c_in, c_out, kernel_size=kernel, stride=stride), nn.ReLU()]
        conv = nn.Sequential(*layers, nn.Flatten())
        with th.no_grad():
            conv_out = conv(th.zeros(1, in_channels, height, width)).shape[1]
        self.patch_net = nn.Sequential(conv, nn.Linear(conv_out, patch_features), nn.ReLU())
        self.state_net = nn.Sequential(nn.Linear(state_dim, state_features), nn.ReLU()) if state_keys else None
        self.attention = attention
        self.last_attention: dict[str, th.Tensor] = {}
        if attention:  # created last: the layers above draw the same initial weights as without attention
            self.patch_attention = SpatialAttention(channels[-1])
            self.state_attention = (
                StateAttention(state_dim, attention_hidden, attention_gate_scale) if state_keys else None
            )

    def forward(self, observations: TensorDict) -> th.Tensor:
        if not self.attention:
            patch = self.patch_net(observations[self.patch_key] * self.patch_scale)
        else:
            conv, head = cast(nn.Sequential, self.patch_net[0]), self.patch_net[1:]
            features = observations[self.patch_key] * self.patch_scale
            for layer in cast(nn.Sequential, conv[:-1]):  # every layer but the Flatten
                features = layer(features)
            weights = self.patch_attention(features)
            cells = weights.shape[1] * weights.shape[2]
            patch = head(conv[-1](features * (weights * cells).unsqueeze(1)))
            self.last_attention = {"patch": weights.detach().cpu()}
        if self.state_net is None:
            return patch
        state = th.cat([observations[k].flatten(start_dim=1) for k in self.state_keys], dim=1)
        if self.attention and self.state_attention is not None:
            gates = self.state_attention(state)
            state = state * gates
            self.last_attention["state"] = gates.detach().cpu()
        return th.cat([patch, self.state_net(state)], dim=1)


class StateAttentionExtractor(BaseFeaturesExtractor):
    """Flattened ``Box`` observation times seed 000's non-spatial attention weights.

    For the ``Box`` observations of ``zero`` (3 entries) and ``immediate`` (6) sensing: the input
    is flattened and, with ``attention=True`` (default), multiplied element-wise by
    ``gate_scale * sigmoid(FC(tanh(FC(x))))`` (:class:`StateAttention`, ``hidden`` units; ``gate_scale=2``
    starts as the identity). ``features_dim`` is the
    flattened size; the policy's ``net_arch`` adds depth after it, so with ``attention=False`` this
    is exactly SB3's ``FlattenExtractor``.

    ``last_attention``: ``{"state": (B, d) sigmoid weights}`` of the latest :meth:`forward`
    (detached, on the CPU); empty when ``attention=False``.
    """

    def __init__(
        self, observation_space: gym.Space, attention: bool = True, hidden: int = 32, gate_scale: float = 1.0
    ) -> None:
        name = type(self).__name__
        if not isinstance(observation_space, gym.spaces.Box):
            raise ValueError(
                f"{name} needs a Box observation space; got {type(observation_space).__name__} "
                f"(use PatchStateExtractor for the Dict observations of local sensing)"
            )
        _check_attention_args(name, attention, hidden, "hidden", gate_scale, "gate_scale")
        dim = get_flattened_obs_dim(observation_space)
        super().__init__(observation_space, features_dim=dim)
        self.flatten = nn.Flatten()
        self.attention = attention
        self.last_attention: dict[str, th.Tensor] = {}
        self.state_attention = StateAttention(dim, hidden, gate_scale) if attention else None

    def forward(self, observations: th.Tensor) -> th.Tensor:
        state = self.flatten(observations)
        if self.state_attention is None:
            return state
        gates = self.state_attention(state)
        self.last_attention = {"state": gates.detach().cpu()}
        return state * gates


class PatchEmbedding(nn.Module):
    """A convolution whose stride is its kernel ``p``, written as a reshape and one ``Linear`` (the input is
    cropped to whole patches): the same function as ``Conv2d(c_in, c_out, p, stride=p)``, with a backward
    pass that is one matrix product (2-5x faster than the convolution's on this CPU, issue 16)."""

    def __init__(self, c_in: int, c_out: int, p: int) -> None:
        super().__init__()
        self.p = p
        self.linear = nn.Linear(c_in * p * p, c_out)

    def forward(self, x: th.Tensor) -> th.Tensor:
        b, c, h, w = x.shape
        p = self.p
        nh, nw = h // p, w // p
        x = x[:, :, : nh * p, : nw * p].reshape(b, c, nh, p, nw, p).permute(0, 2, 4, 1, 3, 5)
        return self.linear(x.reshape(b, nh, nw, c * p * p)).permute(0, 3, 1, 2)


class ImageStackExtractor(BaseFeaturesExtractor):
    """One small CNN per 3-D entry of a ``Dict`` observation (images and map crops), concatenated.

    Made for ``navrl/IndoorExplore-v0`` (seed 001): ``depth`` (1, 48, 64) float in [0, 4],
    ``semantics`` (K, 48, 64) and ``map`` (4, C, C) one-hot uint8; an entry whose space's ``high`` is
    not 1 is scaled by ``1 / high`` (depth to [0, 1]). Per entry: a :class:`PatchEmbedding` of
    ``p = patch.get(key, max(1, min(H, W) // 12))`` (4 px for 48 x 64 images, 5 cells for a 61 x 61
    crop, 3 for 41 x 41; a last partial row or column of patches is dropped) to ``channels[0]``,
    ReLU, a 3 x 3 stride-2 convolution to ``channels[1]`` where the patch grid is at least 3 x 3,
    ReLU, flatten, Linear to ``features``, ReLU. Seed 001 used two pretrained ResNet18s, which need
    weights this project cannot download; patch embeddings are what trains fast on a CPU
    (:data:`LAYOUTS`, ``patchify``). ``features_dim`` is ``features`` times the number of entries;
    the policy's ``net_arch`` (seed 001: [128, 64] for the actor and the critic) comes after. Flat
    entries (1-D Boxes), if any, pass through a Linear to ``features`` too.
    """

    def __init__(
        self,
        observation_space: gym.Space,
        features: int = 64,
        channels: tuple[int, int] = (16, 32),
        patch: dict[str, int] | None = None,
    ) -> None:
        name = type(self).__name__
        if not isinstance(observation_space, gym.spaces.Dict) or not observation_space.spaces:
            raise ValueError(f"{name} needs a Dict observation space; got {observation_space}")
        channels = tuple(channels)  # type: ignore[assignment]  # a YAML list is fine too
        if len(channels) != 2 or not all(isinstance(c, int) and c >= 1 for c in channels):
            raise ValueError(f"{name}.channels must be two positive ints; got {channels!r}")
        if not isinstance(features, int) or features < 1:
            raise ValueError(f"{name}.features must be a positive int; got {features!r}")
        patch = dict(patch or {})
        unknown = sorted(set(patch) - set(observation_space.spaces))
        if unknown:
            raise ValueError(f"{name}.patch names no entry of the observation: {unknown}")
        super().__init__(observation_space, features_dim=features * len(observation_space.spaces))
        self.keys = list(observation_space.spaces)
        nets: dict[str, nn.Module] = {}
        self.scales: dict[str, float] = {}
        for key, space in observation_space.spaces.items():
            if not isinstance(space, gym.spaces.Box) or len(space.shape) not in (1, 3):
                raise ValueError(f"{name}: entry {key!r} must be a 1-D or 3-D Box; got {space}")
            high = float(space.high.max())
            if math.isfinite(high) and high > 0 and high != 1.0:
                self.scales[key] = 1.0 / high
            if len(space.shape) == 1:
                nets[key] = nn.Sequential(nn.Linear(space.shape[0], features), nn.ReLU())
                continue
            c_in, h, w = space.shape
            p = patch.get(key, max(1, min(h, w) // 12))
            if not isinstance(p, int) or not 1 <= p <= min(h, w):
                raise ValueError(f"{name}.patch[{key!r}] must be an int in [1, {min(h, w)}]; got {p!r}")
            layers: list[nn.Module] = [PatchEmbedding(c_in, channels[0], p), nn.ReLU()]
            if min(h // p, w // p) >= 3:
                layers += [nn.Conv2d(channels[0], channels[1], kernel_size=3, stride=2), nn.ReLU()]
            conv = nn.Sequential(*layers, nn.Flatten())
            with th.no_grad():
                n_out = conv(th.zeros(1, c_in, h, w)).shape[1]
            nets[key] = nn.Sequential(conv, nn.Linear(n_out, features), nn.ReLU())
        self.nets = nn.ModuleDict(nets)

    def forward(self, observations: TensorDict) -> th.Tensor:
        out = []
        for k in self.keys:
            x = observations[k]
            out.append(self.nets[k](x * self.scales[k] if k in self.scales else x))
        return th.cat(out, dim=1)
