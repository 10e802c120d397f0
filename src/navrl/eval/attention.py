"""Where a trained agent looks: its self-attention weights along one episode of a test set.

Seed 000 visualises its self-attention modules "through softmax outputs from module" and finds the
"most attended area is focused on nearby high gradients". For an agent trained with
``PatchStateExtractor(attention=True)`` or ``StateAttentionExtractor``
(:mod:`navrl.agents.extractors`):

- :func:`record_attention` runs one episode on case ``i`` of a test set (a one-row batch placed
  on the case as :func:`navrl.eval.evaluate.evaluate` places row ``i``) and records, per
  decision, the pose, the elevation patch, the state vector and the extractor's
  ``last_attention``.
- :func:`plot_attention` draws the terrain around the path with ``snapshots`` marked decisions
  and, per snapshot, the patch with the softmax weights over it and the state weights as bars;
  it saves the PNG atomically and the records beside it as ``.npz``.
- :func:`attention_on_steep_share` measures the seed's claim: the attention mass on the steepest
  20 % of the patch, against the 20 % that uniform attention would put there.

``plot_attention(record_attention("path/to/agent.zip", "rough-terrain-100", case=0), "att.png")``
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

import navrl
from navrl.agents.agent_file import AgentPolicy
from navrl.eval.evaluate import env_options
from navrl.eval.test_sets import TestSet, load_test_set

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from navrl.worlds.terrain import Terrain

STATE_LABELS = {
    "navrl/RoughTerrain-v0": ("roll", "pitch", "goal angle", "forward ok", "right ok", "left ok"),
}
"""Names of the state vector's entries per env (RoughTerrain: ``_observe``'s column order; zero
sensing has the first three)."""
STEEP_SHARE = 0.2
"""Share of the patch counted as steep by :func:`attention_on_steep_share`."""
MARGIN_M = 4.0
"""Terrain shown around the path in :func:`plot_attention` [m]."""


@dataclass
class AttentionEpisode:
    """One episode of an agent with its attention, one entry per decision (T decisions)."""

    agent: str
    test_set: str
    case: int
    sensing: str
    outcome: str
    """``success``, ``tip_over``, ``off_map`` or ``timeout`` (also when ``max_steps`` cut it)."""
    poses: NDArray[np.float64]
    """(T + 1, 3) x [m], y [m], yaw [rad]: the pose of each decision, then the final pose."""
    goal: NDArray[np.float64]
    """(2,) goal x, y [m]."""
    actions: NDArray[np.int64]
    """(T,) actions taken."""
    state: NDArray[np.float32]
    """(T, d) the state vector the agent saw (the whole observation for Box sensing)."""
    patch: NDArray[np.float32] | None
    """(T, H, W) elevation patch [m] relative to the vehicle (row back to front, column left to right)."""
    patch_attention: NDArray[np.float32] | None
    """(T, h, w) softmax weights over the last conv feature map (each sums to 1)."""
    state_attention: NDArray[np.float32] | None
    """(T, d) sigmoid weights of the state entries."""
    state_labels: tuple[str, ...]
    terrain: Terrain
    """The terrain of the case (privileged; for the picture only)."""

    @property
    def steps(self) -> int:
        return len(self.actions)

    def arrays(self) -> dict[str, NDArray[Any]]:
        """The per-step records (and the case's identity) as arrays, as :func:`plot_attention` saves them."""
        out: dict[str, NDArray[Any]] = {
            "poses": self.poses,
            "goal": self.goal,
            "actions": self.actions,
            "state": self.state,
            "state_labels": np.array(self.state_labels),
            "case": np.array(self.case),
            "outcome": np.array(self.outcome),
        }
        for key in ("patch", "patch_attention", "state_attention"):
            value = getattr(self, key)
            if value is not None:
                out[key] = value
        if self.patch is not None and self.patch_attention is not None:
            out["steep_attention"] = attention_on_steep_share(self.patch, self.patch_attention)
        return out


def attention_extractor(model: Any) -> Any:
    """The features extractor of an SB3 / navrl model, if it records attention; else ``ValueError``.

    Looks at ``policy.q_net.features_extractor`` (navrl's Rainbow and its recurrent variant),
    ``policy.features_extractor`` (PPO, A2C, DQN), ``policy.pi_features_extractor`` and
    ``policy.actor.features_extractor`` (SAC), in this order.
    """
    policy = model.policy
    extractor = getattr(getattr(policy, "q_net", None), "features_extractor", None)
    for name in ("features_extractor", "pi_features_extractor"):
        extractor = extractor if extractor is not None else getattr(policy, name, None)
    if extractor is None:
        extractor = getattr(getattr(policy, "actor", None), "features_extractor", None)
    if extractor is None:
        raise ValueError(f"{type(model).__name__} model has no features extractor to read attention from")
    if not getattr(extractor, "attention", False) or not hasattr(extractor, "last_attention"):
        raise ValueError(
            f"the agent's features extractor {type(extractor).__name__} has no attention; train it with "
            "features_extractor_class PatchStateExtractor (features_extractor_kwargs attention: true) "
            "or StateAttentionExtractor"
        )
    return extractor


def record_attention(
    agent: AgentPolicy | str | Path,
    test_set: TestSet | str = "rough-terrain-100",
    case: int = 0,
    *,
    max_steps: int | None = None,
    overrides: dict[str, Any] | None = None,
) -> AttentionEpisode:
    """Run ``agent`` (a policy, agent file or shipped name) once on ``case`` of ``test_set``, recording attention.

    ``max_steps`` caps the episode (default: the env's time limit); ``overrides`` are env options
    as in :func:`~navrl.eval.evaluate.evaluate`. The agent acts with :meth:`AgentPolicy.act`, so a
    recurrent agent carries its state; right after each decision the extractor's
    ``last_attention`` is read.
    """
    policy = agent if isinstance(agent, AgentPolicy) else AgentPolicy(agent)
    extractor = attention_extractor(policy.model)
    cases = test_set if isinstance(test_set, TestSet) else load_test_set(test_set)
    if not isinstance(case, int) or not 0 <= case < len(cases.cases):
        raise ValueError(f"case must be an index into the {len(cases.cases)} cases of {cases.name!r}; got {case!r}")
    if max_steps is not None and (not isinstance(max_steps, int) or max_steps < 1):
        raise ValueError(f"max_steps must be a positive int or None; got {max_steps!r}")
    limit = {} if max_steps is None else {"max_episode_steps": max_steps}
    env = navrl.make_vec(cases.env_id, num_envs=1, **limit, **env_options(cases, policy.sensing, overrides))
    policy.check_env(cases.env_id, env.single_observation_space)
    env.autoreset = False
    row_options = {key: value[case : case + 1] for key, value in cases.options().items()}  # row 0 on case i
    obs, _ = env.reset(seed=cases.seed, options=row_options)
    goal = np.asarray(env.goal[0], np.float64).copy()  # type: ignore[attr-defined]
    terrain = env.terrain_of(0)  # type: ignore[attr-defined]
    poses, actions, states, patches = [env.pose[0].copy()], [], [], []  # type: ignore[attr-defined]
    weights: dict[str, list[NDArray[np.float32]]] = {"patch": [], "state": []}
    outcome = "timeout"
    patch_key = getattr(extractor, "patch_key", None)
    while True:
        if isinstance(obs, dict):  # the extractor's state vector: its non-patch keys, flattened, in its order
            keys = getattr(extractor, "state_keys", [k for k in obs if k != patch_key])
            states.append(np.concatenate([np.asarray(obs[k][0], np.float32).ravel() for k in keys]))
            if patch_key in obs:
                patches.append(np.asarray(obs[patch_key])[0, 0].copy())
        else:
            states.append(np.asarray(obs[0], np.float32).ravel().copy())
        extractor.last_attention = {}
        action = policy.act(obs, env.planner_info())
        if not extractor.last_attention:
            raise ValueError(f"{type(extractor).__name__} recorded no attention while the agent acted")
        for key in weights:
            if key in extractor.last_attention:
                weights[key].append(extractor.last_attention[key][0].numpy().astype(np.float32))
        obs, _, terminated, truncated, info = env.step(action)
        actions.append(int(np.asarray(action).reshape(-1)[0]))
        poses.append(env.pose[0].copy())  # type: ignore[attr-defined]
        if terminated[0] or truncated[0]:
            outcome = str(info["final_info"]["outcome"][0])
            break
    env.close()
    d = len(states[0])
    labels = STATE_LABELS.get(cases.env_id, ())
    return AttentionEpisode(
        agent=policy.name,
        test_set=cases.name,
        case=case,
        sensing=policy.sensing,
        outcome=outcome,
        poses=np.asarray(poses, np.float64),
        goal=goal,
        actions=np.asarray(actions, np.int64),
        state=np.asarray(states),
        patch=np.asarray(patches) if patches else None,
        patch_attention=np.asarray(weights["patch"]) if weights["patch"] else None,
        state_attention=np.asarray(weights["state"]) if weights["state"] else None,
        state_labels=tuple(labels[:d]) if len(labels) >= d else tuple(f"s{i}" for i in range(d)),
        terrain=terrain,
    )


def upsample_attention(weights: NDArray[np.floating], shape: tuple[int, int]) -> NDArray[np.float64]:
    """(..., h, w) weights spread over a (..., H, W) grid, each cell's mass shared by the pixels it covers.

    Pixel (i, j) belongs to cell (i * h // H, j * w // W): exact for ``layout="patchify"`` (4 x 4
    blocks), and for the overlapping receptive fields of the other layouts the cell whose centre
    region the pixel lies in. The result sums to what ``weights`` sums to.
    """
    weights = np.asarray(weights, np.float64)
    rows, cols = _cell_of_pixel(weights.shape[-2:], shape)
    counts = np.bincount(rows)[:, None] * np.bincount(cols)[None, :]
    return (weights / counts)[..., rows[:, None], cols[None, :]]


def _cell_of_pixel(cells: tuple[int, ...], shape: tuple[int, ...]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Row and column of the (h, w) cell each pixel row / column of an (H, W) grid lies in."""
    (h, w), (height, width) = cells, shape
    if h > height or w > width:
        raise ValueError(f"cannot spread {h} x {w} cells over a coarser {height} x {width} grid")
    return np.arange(height) * h // height, np.arange(width) * w // width


def attention_on_steep_share(
    patch: NDArray[np.floating], weights: NDArray[np.floating], *, share: float = STEEP_SHARE
) -> NDArray[np.float64]:
    """Attention mass on the steepest ``share`` of the patch, per snapshot: (..., H, W), (..., h, w) -> (...,).

    Steepness is the height gradient magnitude of the patch (``numpy.gradient``, per pixel); the
    steepest ``round(share * H * W)`` pixels form the steep set, and the result is the part of the
    (upsampled, :func:`upsample_attention`) attention that falls on them. Uniform attention gives
    ``share`` (0.2); seed 000's "attention focuses on nearby high gradients" means clearly more.
    """
    if not 0 < share < 1:
        raise ValueError(f"share must be in (0, 1); got {share!r}")
    patch = np.asarray(patch, np.float64)
    weights = np.asarray(weights, np.float64)
    if patch.shape[:-2] != weights.shape[:-2]:
        raise ValueError(f"patch {patch.shape} and weights {weights.shape} must have the same leading shape")
    gy, gx = np.gradient(patch, axis=(-2, -1))
    steepness = np.hypot(gx, gy).reshape(*patch.shape[:-2], -1)
    k = max(1, round(share * steepness.shape[-1]))
    steep = np.argsort(steepness, axis=-1)[..., -k:]
    mass = upsample_attention(weights, patch.shape[-2:]).reshape(steepness.shape)
    return np.take_along_axis(mass, steep, axis=-1).sum(axis=-1)


def snapshot_steps(steps: int, snapshots: int) -> NDArray[np.int64]:
    """Up to ``snapshots`` decision indices evenly spaced over ``steps`` decisions, first and last included."""
    return np.unique(np.linspace(0, steps - 1, snapshots).round().astype(np.int64))


def plot_attention(
    episode: AttentionEpisode,
    path: str | os.PathLike[str],
    *,
    snapshots: int = 6,
    save_records: bool = True,
) -> Path:
    """Save a picture of ``episode``'s attention to ``path`` (PNG, atomic) and, by default, its records as ``.npz``.

    Top: the terrain heights around the path, with the trajectory, start, goal and the
    ``snapshots`` decisions (evenly spaced) numbered. Below, per snapshot: the elevation patch as
    the driver sees it (forward up; ``terrain`` colours) with the patch attention relative to
    uniform (``weights * h * w``; 1 = uniform) overlaid in ``hot`` where it exceeds uniform
    (transparent elsewhere), titled with the attention mass
    on the steepest 20 % of the patch; and the state weights as bars (a dashed line at 1, the
    unchanged input, when a gate exceeds it). The figure title gives the
    mean of that mass over all decisions against uniform's 20 %. Returns the PNG's path.
    """
    import matplotlib
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    from navrl.core.io import atomic_write_bytes
    from navrl.viz.terrain_plot import save_figure

    if not isinstance(snapshots, int) or snapshots < 1:
        raise ValueError(f"snapshots must be a positive int; got {snapshots!r}")
    path = Path(path)
    picks = snapshot_steps(episode.steps, snapshots)
    has_patch = episode.patch is not None and episode.patch_attention is not None
    has_state = episode.state_attention is not None
    rows = 1 + has_patch + has_state
    k = len(picks)
    fig = Figure(figsize=(max(2.3 * k, 8.0), 4.2 + 2.4 * has_patch + 2.0 * has_state), layout="constrained")
    grid = fig.add_gridspec(rows, k, height_ratios=[2.0] + [1.2] * has_patch + [1.0] * has_state)
    _plot_path(fig.add_subplot(grid[0, :]), episode, picks)

    title = f"{episode.agent} on {episode.test_set} case {episode.case} ({episode.sensing}): "
    title += f"{episode.outcome} after {episode.steps} steps"
    if has_patch:
        assert episode.patch is not None and episode.patch_attention is not None
        steep = attention_on_steep_share(episode.patch, episode.patch_attention)
        title += f"\nattention on the steepest {STEEP_SHARE:.0%} of the patch: {steep.mean():.0%} on average "
        title += f"(uniform: {STEEP_SHARE:.0%})"
        cells = episode.patch_attention.shape[1] * episode.patch_attention.shape[2]
        relative = episode.patch_attention[picks] * cells
        vmax = max(float(relative.max()), 2.0)  # uniform attention (1) at mid-scale
        hot = matplotlib.colormaps["hot"]
        clip = float(np.abs(episode.patch[picks]).max()) or 1.0
        for col, t in enumerate(picks):
            ax = fig.add_subplot(grid[1, col])
            size = episode.patch.shape[-1]
            ax.imshow(
                episode.patch[t], origin="lower", cmap="terrain", vmin=-clip, vmax=clip, extent=(0, size, 0, size)
            )
            cell_rows, cell_cols = _cell_of_pixel(relative.shape[-2:], episode.patch.shape[-2:])
            pixels = relative[col][cell_rows[:, None], cell_cols[None, :]]  # each cell's value on its pixels
            overlay = hot(pixels / vmax)
            # transparent at or below uniform attention, opaque where attended most: the terrain shows through
            overlay[..., 3] = 0.85 * np.clip((pixels - 1.0) / (vmax - 1.0), 0.0, 1.0)
            ax.imshow(overlay, origin="lower", extent=(0, size, 0, size))
            ax.set_title(f"{col + 1}: step {t}, steep {steep[t]:.0%}", fontsize=8)
            ax.set_xticks([])
            ax.set_yticks([])
        scale = ScalarMappable(Normalize(0.0, vmax), cmap=hot)
        fig.colorbar(scale, ax=fig.axes[-1], label="attention / uniform", shrink=0.8)
    if has_state:
        assert episode.state_attention is not None
        top = max(1.0, 1.05 * float(episode.state_attention.max()))  # gates reach 2 with gate scale 2
        for col, t in enumerate(picks):
            ax = fig.add_subplot(grid[rows - 1, col])
            ax.bar(range(len(episode.state_labels)), episode.state_attention[t], color="tab:orange")
            ax.set_ylim(0.0, top)
            if top > 1.0:
                ax.axhline(1.0, color="grey", lw=0.8, ls="--")  # weight 1: the input passes unchanged
            ax.set_xticks(range(len(episode.state_labels)), episode.state_labels, rotation=60, fontsize=7)
            ax.tick_params(axis="y", labelsize=7)
            ax.set_title(f"{col + 1}: state weights", fontsize=8)
    fig.suptitle(title, fontsize=9)
    save_figure(fig, path)
    if save_records:
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **episode.arrays())  # type: ignore[arg-type]
        atomic_write_bytes(path.with_suffix(".npz"), buffer.getvalue())
    return path


def _plot_path(ax: Axes, episode: AttentionEpisode, picks: NDArray[np.int64]) -> None:
    """Terrain heights around the path, the trajectory, start, goal and the numbered snapshots."""
    terrain = episode.terrain
    xy = np.vstack([episode.poses[:, :2], episode.goal[None]])
    x0, x1, y0, y1 = terrain.extent
    lo = np.maximum(xy.min(axis=0) - MARGIN_M, (x0, y0))
    hi = np.minimum(xy.max(axis=0) + MARGIN_M, (x1, y1))
    ox, oy = terrain.origin
    c = terrain.cell_m
    ix0, iy0 = (int(v) for v in np.floor((lo - (ox, oy)) / c))
    ix1, iy1 = (int(v) + 1 for v in np.ceil((hi - (ox, oy)) / c))
    crop = terrain.heights[iy0:iy1, ix0:ix1]
    extent = (
        ox + (ix0 - 0.5) * c,
        ox + (ix0 + crop.shape[1] - 0.5) * c,
        oy + (iy0 - 0.5) * c,
        oy + (iy0 + crop.shape[0] - 0.5) * c,
    )
    im = ax.imshow(crop, origin="lower", extent=extent, cmap="viridis", interpolation="nearest")
    ax.figure.colorbar(im, cax=ax.inset_axes((1.02, 0.0, 0.03, 1.0)), label="height [m]")
    ax.plot(episode.poses[:, 0], episode.poses[:, 1], color="white", lw=1.5, label="path")
    ax.plot(*episode.poses[0, :2], "o", color="tab:blue", label="start")
    ax.plot(*episode.goal, "*", color="tab:red", markersize=12, label="goal")
    for n, t in enumerate(picks, start=1):
        x, y, yaw = episode.poses[t]
        ax.plot(x, y, "o", color="black", markersize=4)
        ax.annotate(str(n), (x, y), textcoords="offset points", xytext=(4, 4), color="black", fontsize=8, weight="bold")
        ax.arrow(x, y, 0.8 * np.cos(yaw), 0.8 * np.sin(yaw), color="black", width=0.03, head_width=0.25)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.set_anchor("C")
    ax.legend(loc="upper right", fontsize=7)
