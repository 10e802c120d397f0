"""``navrl demo``: the main job on its embedded defaults (the shipped agents and every baseline on
rough-terrain-100, then moose-10x10 and lidar-nav-100), its tables and its report."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from navrl.cli.common import Command, writable_folder
from navrl.cli.evaluate import run_evaluations

DEMO_POLICIES = (
    "agent:rainbow-lstm-zero",
    "agent:ppo-zero",
    "potential-field",
    "agent:rainbow-lstm-immediate",
    "agent:ppo-immediate",
    "ego-graph:1",
    "agent:rainbow-lstm-local-centered",
    "agent:ppo-local-centered",
    "agent:rainbow-lstm-local-ahead",
    "agent:ppo-local-ahead",
    "ego-graph:5",
    "greedy",
    "a-star",
    "bearing-only",
    "random",
)
"""The main job on rough-terrain-100: each shipped agent (seed 000's Rainbow-LSTM with attention,
and PPO) beside its matching baseline (seed 000's pairing: zero range vs Baseline-1, immediate
range vs Baseline-2 depth 1, local range vs Baseline-2 depth 5), then the other baselines."""
ATTENTION_AGENT = "rainbow-lstm-local-ahead"
"""Its self-attention along one rough-terrain-100 episode is drawn into the demo report."""
MOOSE_DEMO_POLICIES = ("agent:moose-ppo", "agent:moose-a2c-paper", "greedy", "a-star")
"""moose-10x10 (seed 003): navrl's learned policy, the paper's A2C as it was, Greedy, A* (full map)."""
LIDAR_DEMO_AGENTS = {
    "lidar-15": ("lidar-nav-sac-lidar-15", "lidar-nav-ppo-lidar-15"),
    "lidar-15-down-10": ("lidar-nav-sac-lidar-15-down-10", "lidar-nav-ppo-lidar-15-down-10"),
}
"""lidar-nav-100 (seed 002): SAC and PPO with the full and the pooled lidar; DWA runs in every scenario."""


def _demo_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--test-set",
        default=None,
        help="only this RoughTerrain test set (name or file); default: rough-terrain-100, moose-10x10, lidar-nav-100",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the example episode picture")
    parser.add_argument("--out", type=Path, default=Path("runs/demo"), help="folder for the report")


def _demo(args: argparse.Namespace) -> int:
    from navrl.agents.agent_file import shipped_agents

    out: Path = args.out
    writable_folder(out)
    shipped = shipped_agents()

    def available(specs: tuple[str, ...]) -> list[str]:
        return [p for p in specs if not p.startswith("agent:") or p.removeprefix("agent:") in shipped]

    test_set = args.test_set or "rough-terrain-100"
    run_evaluations(available(DEMO_POLICIES), test_set, None, 4, out, "navrl demo", full_tables=False)
    _save_pictures(out, "navrl/RoughTerrain-v0", "zero", args.seed)
    if ATTENTION_AGENT in shipped:
        from navrl.eval.attention import plot_attention, record_attention

        episode = record_attention(ATTENTION_AGENT, "rough-terrain-100", case=0)
        print(f"attention of {ATTENTION_AGENT} along case 0: {plot_attention(episode, out / 'attention.png')}")
    print(f"report (tables, episode records, plots) in {out}/")
    if args.test_set is None:  # the whole main job: the other two protocols too
        run_evaluations(available(MOOSE_DEMO_POLICIES), "moose-10x10", None, 4, out / "moose-10x10", "navrl demo")
        print(f"moose-10x10 report in {out / 'moose-10x10'}/")
        agents = [f"agent:{a}" for names in LIDAR_DEMO_AGENTS.values() for a in names if a in shipped]
        lidar = out / "lidar-nav-100"
        run_evaluations(
            [*agents, "dwa"], "lidar-nav-100", None, 0, lidar, "navrl demo", scenarios=list(LIDAR_DEMO_AGENTS)
        )
        print(f"lidar-nav-100 table in {lidar}/")
    from navrl.eval.html_report import write_html_report

    print(f"HTML report (open in a browser): {write_html_report(out)}")
    return 0


DEMO = Command(
    "demo",
    help="the main job: shipped agents and baselines on a test set, tables, report",
    arguments=_demo_arguments,
    run=_demo,
)


def _save_pictures(out: Path, env_id: str, sensing: str, seed: int) -> None:
    """A heatmap of the first world and the last frame of one bearing-only episode."""
    import gymnasium as gym

    from navrl.core.io import atomic_write_bytes
    from navrl.planners import BearingOnly
    from navrl.viz.terrain_plot import plot_terrain

    env = gym.make(env_id, sensing=sensing, render_mode="rgb_array")
    obs, info = env.reset(seed=seed)
    policy = BearingOnly()
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(int(policy.act(obs[None])[0]))
    frame = env.render()
    assert isinstance(frame, np.ndarray)
    batched = env.unwrapped.batched  # type: ignore[attr-defined]
    plot_terrain(batched.terrain_of(0), title=f"world {info['world_id']}", path=out / "terrain.png")
    atomic_write_bytes(out / "episode.png", _png(frame))


def _png(frame: np.ndarray) -> bytes:
    import io

    from matplotlib.image import imsave

    buffer = io.BytesIO()
    imsave(buffer, frame, format="png")
    return buffer.getvalue()
