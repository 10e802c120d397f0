"""Episode videos: every env renders what its robot senses, frames change, the files read back.

- ``render()`` (render_mode="rgb_array") of every registered env, in a sensing mode with a spatial
  sensor: an RGB uint8 frame, not blank, with the sensed rays / outline drawn (orange pixels), that
  changes as the robot moves;
- :class:`navrl.viz.video.EpisodeVideo`: the MP4 and GIF read back with imageio (frame count, size);
- ``navrl eval --video 1``: ``OUT/videos/<method>/case-0.mp4|.gif``, one MP4 frame per step of the
  case plus its first;
- Gymnasium's ``RecordVideo`` wrapper records an episode of one env.
"""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import navrl
from navrl.cli import main
from navrl.viz.sensing import RAY
from navrl.viz.video import EpisodeVideo, pad_frame, video_stem

iio = pytest.importorskip("imageio.v3")
pytest.importorskip("imageio_ffmpeg")

SENSING = {
    "navrl/RoughTerrain-v0": "local-ahead",  # the patch's outline
    "navrl/Moose-v0": "lidar",  # 3D lidar rays
    "navrl/LidarNav-v0": "lidar-100",  # 2D lidar beams (drawn red by render_occupancy)
    "navrl/IndoorExplore-v0": "O1",  # depth camera rays
    "navrl/UAVGoalNav-v0": "O2",
    "navrl/WaypointNav3D-v0": "depth",
    "navrl/WaypointExplore-v0": "crop",  # the observed crop's square
}


def _sensed_pixels(frame: np.ndarray, env_id: str) -> int:
    if env_id == "navrl/LidarNav-v0":
        return int(np.all(frame == (220, 30, 30), axis=-1).sum())
    near = np.abs(frame.astype(int) - np.array(RAY)).max(axis=-1) < 40  # matplotlib blends its lines
    return int(near.sum())


@pytest.mark.parametrize("env_id", navrl.ENV_IDS)
def test_every_env_renders_robot_and_sensing_and_frames_change(env_id: str) -> None:
    assert set(SENSING) == set(navrl.ENV_IDS)
    env = gym.make(env_id, sensing=SENSING[env_id], render_mode="rgb_array")
    assert env.metadata["render_fps"] > 0 and "rgb_array" in env.metadata["render_modes"]
    env.reset(seed=1)
    env.action_space.seed(1)
    first = env.render()
    assert isinstance(first, np.ndarray) and first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    assert len(np.unique(first.reshape(-1, 3), axis=0)) >= 4, "the frame is blank"
    assert _sensed_pixels(first, env_id) > 20, "what the robot senses is not drawn"
    for _ in range(8):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    later = env.render()
    assert isinstance(later, np.ndarray) and later.shape == first.shape
    assert (later != first).any(axis=-1).sum() > 10, "the frame did not change as the robot moved"
    env.close()


def test_episode_video_files_read_back(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    stem = tmp_path / "videos" / "m" / "case-0"
    with EpisodeVideo(stem, fps=10, gif_frames=8, gif_width=40) as video:
        for _ in range(30):
            video.append(rng.integers(0, 255, (50, 70, 3), dtype=np.uint8))  # padded to 64 x 80
    frames = iio.imread(stem.with_suffix(".mp4"), plugin="FFMPEG", index=None)
    assert frames.shape == (30, 64, 80, 3)
    gif = iio.imread(stem.with_suffix(".gif"), index=None)
    assert 4 <= len(gif) <= 8 and gif.shape[1:3] == (32, 40)  # every 4th frame, every 2nd pixel
    assert sorted(p.name for p in stem.parent.iterdir()) == ["case-0.gif", "case-0.mp4"]  # no temporary files
    with pytest.raises(ValueError, match="grew"):
        v = EpisodeVideo(tmp_path / "x")
        v.append(np.zeros((16, 16, 3), np.uint8))
        v.append(np.zeros((32, 16, 3), np.uint8))
    v.abort()
    assert not list(tmp_path.glob("*x*"))
    with pytest.raises(ValueError, match="uint8"):
        pad_frame(np.zeros((4, 4), np.float32))
    assert video_stem("out", "agent:ppo-zero@zero", 3) == Path("out/videos/agent_ppo-zero_zero/case-3")


def test_eval_video_writes_mp4_and_gif_of_the_first_cases(tmp_path: Path) -> None:
    out = tmp_path / "eval"
    argv = ["eval", "--policy", "dwa", "--test-set", "lidar-nav-val", "--trajectories", "0"]
    assert main([*argv, "--video", "1", "--out", str(out)]) == 0
    mp4, gif = out / "videos" / "dwa" / "case-0.mp4", out / "videos" / "dwa" / "case-0.gif"
    steps = json.loads((out / "episodes.jsonl").read_text().splitlines()[0])["steps"]
    frames = iio.imread(mp4, plugin="FFMPEG", index=None)
    assert frames.shape == (steps + 1, 480, 480, 3)  # the start, then one frame per step
    assert frames[0].std() > 10
    assert np.abs(frames[-1].astype(int) - frames[0]).max() > 50  # the robot moved
    assert iio.imread(gif, index=None).shape[0] >= 2
    assert main([*argv, "--video", "-1", "--out", str(out)]) == 2


def test_gymnasium_record_video_records_an_episode(tmp_path: Path) -> None:
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(
        gym.make("navrl/WaypointNav3D-v0", render_mode="rgb_array", max_episode_steps=12),
        video_folder=str(tmp_path / "recorded"),
        episode_trigger=lambda episode: True,
        disable_logger=True,
    )
    env.reset(seed=0)
    env.action_space.seed(0)
    done, steps = False, 0
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        done, steps = terminated or truncated, steps + 1
    env.close()
    (video,) = (tmp_path / "recorded").glob("*.mp4")
    frames = iio.imread(video, plugin="FFMPEG", index=None)
    assert steps <= frames.shape[0] <= steps + 1 and frames.shape[1:] == (224, 492, 3)
    assert np.abs(frames[-1].astype(int) - frames[0]).max() > 50
