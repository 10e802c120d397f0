"""ONNX export of a trained agent: the greedy policy as one graph, runnable with onnxruntime alone.

:func:`export_onnx` writes the network an agent decides with, as ``predict(obs, deterministic=True)``
does, for every algorithm of the registry:

========================  ===============================================================  ==========================
algorithm                 outputs                                                          state inputs / outputs
========================  ===============================================================  ==========================
ppo, a2c                  ``action`` (Discrete: argmax of the logits; Box: the mean,       none
                          clipped to the action space), ``value`` (batch,)
sac                       ``action`` (tanh of the mean, scaled to the action space),       none
                          ``q_values`` (batch, n_critics) of that action
dqn                       ``action`` (argmax), ``q_values`` (batch, n_actions)             none
rainbow                   ``action`` (argmax of the expected values of the return          none
                          distribution), ``q_values`` (batch, n_actions)
rainbow-lstm              as rainbow, and ``lstm_h_out``, ``lstm_c_out``                   ``lstm_h``, ``lstm_c``
                                                                                           (batch, hidden),
                                                                                           ``episode_start`` (batch,)
recurrent-ppo             as ppo, and ``lstm_h_out``, ``lstm_c_out`` (actor LSTM),         ``lstm_h``, ``lstm_c``
                          ``critic_h_out``, ``critic_c_out`` (critic LSTM, when it has     (layers, batch, hidden),
                          one)                                                             ``critic_h``, ``critic_c``,
                                                                                           ``episode_start`` (batch,)
========================  ===============================================================  ==========================

Observations: a Box space is the input ``obs`` (batch, ...); a Dict space gives one input per key,
named ``obs.<key>`` (e.g. ``obs.patch``, ``obs.state``), each (batch, ...) in the space's dtype. The
batch axis is dynamic. ``episode_start`` (float, 1 where a new episode begins) zeroes the state of
its rows before the step, as SB3 does. A state starts at zeros (shapes in the model's metadata).

The model's metadata (``onnx.ModelProto.metadata_props``) holds ``navrl`` (JSON: the agent's
env id, sensing, env options, algorithm, its input and output names, the state shapes), so a
program with onnxruntime only knows which env to drive and how (``examples/onnx_drive.py``).

The exporter is torch's TorchScript-based one (``torch.onnx.export(..., dynamo=False)``, opset
17): with torch 2.13 on a CPU it exports an LSTM agent in seconds, while the torch.export-based
exporter needs onnxscript and took ~10 times as long on the same network. Needs the ``onnx``
extra (``pip install navrl[onnx]``: onnx; onnxruntime to run and test the models).
"""

from __future__ import annotations

import json
import os
import tempfile
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from torch import nn

from navrl.agents.algorithms import get_algorithm

OPSET = 17
__all__ = ["OPSET", "export_agent_onnx", "export_onnx", "onnx_meta", "zero_state"]


def _obs_names(space: spaces.Space[Any]) -> list[str]:
    return [f"obs.{k}" for k in space.spaces] if isinstance(space, spaces.Dict) else ["obs"]


def _as_obs(space: spaces.Space[Any], inputs: tuple[th.Tensor, ...]) -> Any:
    if isinstance(space, spaces.Dict):
        return {k: x.float() for k, x in zip(space.spaces, inputs, strict=True)}
    return inputs[0].float()


class _Greedy(nn.Module):
    """The greedy decision of a feed-forward SB3 policy (ppo, a2c, sac, dqn, rainbow) as one forward."""

    low: th.Tensor
    high: th.Tensor

    def __init__(self, algo: str, policy: Any, n_obs: int) -> None:
        super().__init__()
        self.algo, self.policy, self.n_obs = algo, policy, n_obs
        space = policy.action_space
        self.box = isinstance(space, spaces.Box)
        if self.box:
            self.register_buffer("low", th.as_tensor(space.low, dtype=th.float32))
            self.register_buffer("high", th.as_tensor(space.high, dtype=th.float32))

    def forward(self, *inputs: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        p = self.policy
        obs = _as_obs(p.observation_space, inputs)
        if self.algo in ("ppo", "a2c"):
            features = p.extract_features(obs)
            pi, vf = features if not p.share_features_extractor else (features, features)
            latent_pi, latent_vf = p.mlp_extractor.forward_actor(pi), p.mlp_extractor.forward_critic(vf)
            return self._action(p.action_net(latent_pi)), p.value_net(latent_vf).flatten()
        if self.algo == "sac":
            mean, _, _ = p.actor.get_action_dist_params(obs)
            squashed = th.tanh(mean)
            q = th.cat(p.critic(obs, squashed), dim=1)
            return self.low + 0.5 * (squashed + 1.0) * (self.high - self.low), q
        if self.algo == "dqn":
            q = p.q_net(obs)
        else:  # rainbow: expected values of the return distribution
            q = p.q_net.q_values(obs)
        return q.argmax(dim=1), q

    def _action(self, out: th.Tensor) -> th.Tensor:
        if self.box:  # SB3's predict clips a Gaussian policy's mean to the action space
            return th.maximum(th.minimum(out, self.high), self.low)
        return out.argmax(dim=1)


class _RainbowLSTMStep(nn.Module):
    """One step of a Rainbow-LSTM agent: (obs..., h, c, episode_start) -> (action, q, h', c')."""

    def __init__(self, policy: Any, n_obs: int) -> None:
        super().__init__()
        self.policy, self.n_obs = policy, n_obs

    def forward(self, *inputs: th.Tensor) -> tuple[th.Tensor, ...]:
        net = self.policy.q_net
        obs = _as_obs(self.policy.observation_space, inputs[: self.n_obs])
        h, c, start = inputs[self.n_obs :]
        h, c = net.step(net.encode(obs), (h, c), start)
        q = net.expected(net.head(h))
        return q.argmax(dim=1), q, h, c


class _RecurrentPPOStep(nn.Module):
    """One step of an sb3-contrib RecurrentPPO agent: actor (and critic) LSTM states in and out."""

    def __init__(self, policy: Any, n_obs: int) -> None:
        super().__init__()
        self.policy, self.n_obs = policy, n_obs
        self.critic_lstm = policy.lstm_critic is not None
        self.greedy = _Greedy("ppo", policy, n_obs)  # for the action of the logits / mean

    def forward(self, *inputs: th.Tensor) -> tuple[th.Tensor, ...]:
        p = self.policy
        obs = _as_obs(p.observation_space, inputs[: self.n_obs])
        states = inputs[self.n_obs : -1]
        start = inputs[-1]
        features = p.extract_features(obs)
        pi, vf = features if not p.share_features_extractor else (features, features)
        keep = (1.0 - start).view(1, -1, 1)
        h, c = states[0] * keep, states[1] * keep
        out_pi, (h, c) = p.lstm_actor(pi.unsqueeze(0), (h, c))
        action = self.greedy._action(p.action_net(p.mlp_extractor.forward_actor(out_pi[0])))
        if self.critic_lstm:
            out_vf, (hv, cv) = p.lstm_critic(vf.unsqueeze(0), (states[2] * keep, states[3] * keep))
            latent_vf = out_vf[0]
        elif p.shared_lstm:
            latent_vf = out_pi[0].detach()
        else:
            latent_vf = p.critic(vf)
        value = p.value_net(p.mlp_extractor.forward_critic(latent_vf)).flatten()
        if self.critic_lstm:
            return action, value, h, c, hv, cv
        return action, value, h, c


def _hypot(g: Any, a: Any, b: Any) -> Any:
    """ONNX of ``torch.hypot`` (which the TorchScript exporter lacks): sqrt(a^2 + b^2)."""
    return g.op("Sqrt", g.op("Add", g.op("Mul", a, a), g.op("Mul", b, b)))


def _register_symbolics() -> None:
    from torch.onnx import register_custom_op_symbolic

    register_custom_op_symbolic("aten::hypot", _hypot, OPSET)


def _state_shapes(algo: str, policy: Any) -> dict[str, list[int | str]]:
    """Name -> shape (``"batch"`` for the batch axis) of each state input."""
    if algo == "rainbow-lstm":
        hidden = int(policy.q_net.lstm_hidden_size)
        return {"lstm_h": ["batch", hidden], "lstm_c": ["batch", hidden]}
    if algo == "recurrent-ppo":
        lstm = policy.lstm_actor
        shapes: dict[str, list[int | str]] = {
            "lstm_h": [lstm.num_layers, "batch", lstm.hidden_size],
            "lstm_c": [lstm.num_layers, "batch", lstm.hidden_size],
        }
        if policy.lstm_critic is not None:
            critic = policy.lstm_critic
            shapes["critic_h"] = [critic.num_layers, "batch", critic.hidden_size]
            shapes["critic_c"] = [critic.num_layers, "batch", critic.hidden_size]
        return shapes
    return {}


def zero_state(meta: dict[str, Any], batch: int) -> dict[str, np.ndarray]:
    """The zero state inputs of an exported recurrent model (``meta``: :func:`onnx_meta`) for ``batch`` rows."""
    return {
        name: np.zeros([batch if d == "batch" else int(d) for d in shape], np.float32)
        for name, shape in meta.get("state", {}).items()
    }


def onnx_meta(path: str | Path) -> dict[str, Any]:
    """The ``navrl`` metadata of an exported ONNX model (read with onnxruntime; ``ValueError`` if absent)."""
    import onnxruntime as ort

    try:
        session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    except Exception as err:  # onnxruntime raises its own kinds on a file that is no model
        raise ValueError(f"{path} is not an ONNX model onnxruntime can load: {str(err).splitlines()[0]}") from None
    props = session.get_modelmeta().custom_metadata_map
    if "navrl" not in props:
        raise ValueError(f"{path} is an ONNX model but not one navrl exported (no 'navrl' metadata)")
    return dict(json.loads(props["navrl"]))


def export_onnx(model: Any, meta: dict[str, Any], path: str | Path) -> Path:
    """Write the greedy policy of ``model`` (an SB3 / navrl algorithm; ``meta``: its agent file's
    metadata, :func:`navrl.agents.agent_file.load_model`) to ``path`` as ONNX, atomically."""
    import onnx

    algo = str(meta["algo"])
    entry = get_algorithm(algo)
    policy = model.policy
    obs_space = policy.observation_space
    if isinstance(obs_space, spaces.Dict) and any(isinstance(s, spaces.Dict) for s in obs_space.spaces.values()):
        raise ValueError("export_onnx handles a Dict observation space of Boxes, not nested Dicts")
    if algo == "sac" and getattr(policy.actor, "use_sde", False):
        raise ValueError("export_onnx: a SAC agent trained with use_sde is not supported")
    known = ("ppo", "a2c", "sac", "dqn", "rainbow", "rainbow-lstm", "recurrent-ppo")
    if algo not in known:
        raise ValueError(f"export_onnx supports {', '.join(known)}; got algorithm {algo!r} ({entry.cls.__name__})")
    policy.set_training_mode(False)
    _register_symbolics()
    names = _obs_names(obs_space)
    states = _state_shapes(algo, policy)
    net: nn.Module
    if algo == "rainbow-lstm":
        net, outputs = _RainbowLSTMStep(policy, len(names)), ["action", "q_values", "lstm_h_out", "lstm_c_out"]
    elif algo == "recurrent-ppo":
        net = _RecurrentPPOStep(policy, len(names))
        outputs = ["action", "value", *(f"{s}_out" for s in states)]
    else:
        net = _Greedy(algo, policy, len(names))
        outputs = ["action", "q_values" if algo in ("sac", "dqn", "rainbow") else "value"]
    inputs = [*names, *states, *(["episode_start"] if states else [])]
    example = [_example(s) for s in (obs_space.spaces.values() if isinstance(obs_space, spaces.Dict) else [obs_space])]
    example += [th.zeros([2 if d == "batch" else int(d) for d in shape]) for shape in states.values()]
    example += [th.zeros(2)] if states else []
    dynamic: dict[str, dict[int, str]] = {n: {0: "batch"} for n in names}
    dynamic.update({n: {shape.index("batch"): "batch"} for n, shape in states.items()})
    dynamic.update({f"{n}_out": {shape.index("batch"): "batch"} for n, shape in states.items()})
    dynamic.update({o: {0: "batch"} for o in outputs if not o.endswith("_out")})
    if states:
        dynamic["episode_start"] = {0: "batch"}
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".onnx")
    os.close(fd)
    try:
        with th.no_grad(), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the TorchScript exporter's deprecation notes and tracer warnings
            th.onnx.export(
                net, tuple(example), tmp, input_names=inputs, output_names=outputs,
                dynamic_axes=dynamic, opset_version=OPSET, dynamo=False,
            )  # fmt: skip
        proto = onnx.load(tmp)
        record = {
            "env_id": meta.get("env_id"),
            "sensing": meta.get("sensing"),
            "env": meta.get("env", {}),
            "algo": algo,
            "name": meta.get("name", ""),
            "observation_space": meta.get("observation_space", str(obs_space)),
            "action_space": str(policy.action_space),
            "inputs": inputs,
            "outputs": outputs,
            "state": states,
        }
        onnx.helper.set_model_props(proto, {"navrl": json.dumps(record)})
        onnx.checker.check_model(proto)
        onnx.save(proto, tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _example(space: spaces.Space[Any]) -> th.Tensor:
    if not isinstance(space, spaces.Box):
        raise ValueError(f"export_onnx handles Box observations (or a Dict of them); got {space}")
    sample = np.zeros((2, *space.shape), space.dtype)
    return th.as_tensor(sample)


def export_agent_onnx(source: str | Path, out: str | Path | None = None) -> Path:
    """The ONNX model of an agent file, a checkpoint or a run's ``best_model.zip`` (``out``: default
    the source with ``.onnx`` for its suffix); what ``navrl export ... --onnx`` runs."""
    from navrl.agents.agent_file import load_model

    source = Path(source)
    model, meta = load_model(source)
    meta.setdefault("name", source.stem)
    return export_onnx(model, meta, Path(out) if out else source.with_suffix(".onnx"))
