"""Episode videos: the frames of ``env.render()`` streamed into an MP4 and a GIF.

:class:`EpisodeVideo` takes one RGB frame per step and writes, when closed, ``STEM.mp4`` (H.264
through imageio-ffmpeg, whose wheel carries its own ffmpeg: no system install) and ``STEM.gif``.
The MP4 is streamed to disk frame by frame (an episode of 1,500 frames of 480 x 480 never sits in
memory); the GIF keeps at most ``gif_frames`` frames, at most ``gif_width`` pixels wide (every
k-th frame, k doubling as the episode grows, its frame time stretched to match), so a GIF stays a
few MB. Both files appear atomically: written under a temporary name, renamed when complete.

Frames are padded (edge colour) to a multiple of 16 pixels on each side, the macro block of
H.264: every frame of a video has the one size of its first frame.

Needs the ``video`` extra (``pip install navrl[video]``: imageio, imageio-ffmpeg).
"""

from __future__ import annotations

import os
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np
from numpy.typing import NDArray

_BLOCK = 16  # H.264 macro block [px]

__all__ = ["EpisodeVideo", "pad_frame", "video_stem"]


def video_stem(folder: str | Path, method: str, case: int) -> Path:
    """``folder/videos/<method>/case-<case>`` (without suffix): where ``navrl eval --video`` writes.

    ``method`` is made a safe folder name (characters other than letters, digits, ``.``, ``_``,
    ``-`` become ``_``), so ``agent:ppo-zero@zero`` lands in ``videos/agent_ppo-zero_zero``.
    """
    safe = "".join(c if c.isalnum() or c in "._-" else "_" for c in method) or "method"
    return Path(folder) / "videos" / safe / f"case-{int(case)}"


def pad_frame(frame: NDArray[np.uint8], shape: tuple[int, int] | None = None) -> NDArray[np.uint8]:
    """``frame`` (H, W, 3) uint8 padded with its edge colour to ``shape`` (default: H and W rounded up to 16)."""
    frame = np.asarray(frame)
    if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
        raise ValueError(f"a video frame must be (H, W, 3) uint8; got {frame.shape} {frame.dtype}")
    h, w = frame.shape[:2]
    th, tw = shape if shape is not None else (-(-h // _BLOCK) * _BLOCK, -(-w // _BLOCK) * _BLOCK)
    if h > th or w > tw:
        raise ValueError(f"a video frame grew from {th} x {tw} to {h} x {w} px within one episode")
    if (h, w) == (th, tw):
        return frame
    return np.pad(frame, ((0, th - h), (0, tw - w), (0, 0)), mode="edge")


class EpisodeVideo:
    """Writes ``stem.mp4`` and ``stem.gif`` of one episode; use as a context manager or call :meth:`close`."""

    def __init__(self, stem: str | Path, *, fps: float = 15.0, gif_frames: int = 200, gif_width: int = 320) -> None:
        if not fps > 0:
            raise ValueError(f"EpisodeVideo.fps must be > 0; got {fps!r}")
        if gif_frames < 2 or gif_width < 16:
            raise ValueError(f"EpisodeVideo needs gif_frames >= 2 and gif_width >= 16; got {gif_frames}, {gif_width}")
        self.stem = Path(stem)
        self.fps = float(fps)
        self.gif_frames = int(gif_frames)
        self.gif_width = int(gif_width)
        self.frames = 0
        """Frames written to the MP4 so far."""
        self.shape: tuple[int, int] | None = None
        self._gif: list[NDArray[np.uint8]] = []
        self._stride = 1
        self._writer: Any = None
        self._tmp_mp4 = self.stem.with_name(f".{self.stem.name}.tmp.mp4")
        self._closed = False

    @property
    def mp4(self) -> Path:
        return self.stem.with_suffix(".mp4")

    @property
    def gif(self) -> Path:
        return self.stem.with_suffix(".gif")

    def append(self, frame: NDArray[np.uint8]) -> None:
        """Add one RGB frame (H, W, 3) uint8."""
        if self._closed:
            raise ValueError(f"EpisodeVideo {self.stem} is closed")
        frame = pad_frame(frame, self.shape)
        if self._writer is None:
            import imageio.v2 as imageio

            self.shape = (frame.shape[0], frame.shape[1])
            self.stem.parent.mkdir(parents=True, exist_ok=True)
            self._writer = imageio.get_writer(
                self._tmp_mp4, format="FFMPEG", fps=self.fps, codec="libx264", quality=7, macro_block_size=_BLOCK
            )
        self._writer.append_data(frame)
        if self.frames % self._stride == 0:
            self._gif.append(self._small(frame))
            if len(self._gif) > self.gif_frames:  # keep every other one, sample half as often from now on
                self._gif = self._gif[::2]
                self._stride *= 2
        self.frames += 1

    def _small(self, frame: NDArray[np.uint8]) -> NDArray[np.uint8]:
        step = -(-frame.shape[1] // self.gif_width)
        return frame[::step, ::step].copy() if step > 1 else frame.copy()

    def close(self) -> tuple[Path, Path] | None:
        """Finish both files; returns their paths (None when no frame was added)."""
        if self._closed:
            return (self.mp4, self.gif) if self.frames else None
        self._closed = True
        if self._writer is None:
            return None
        self._writer.close()
        os.replace(self._tmp_mp4, self.mp4)
        from PIL import Image

        images = [Image.fromarray(f) for f in self._gif]
        tmp_gif = self.gif.with_name(f".{self.gif.name}.tmp")
        duration_ms = round(1000.0 * self._stride / self.fps)
        try:
            images[0].save(tmp_gif, format="GIF", save_all=True, append_images=images[1:], duration=duration_ms, loop=0)
            os.replace(tmp_gif, self.gif)
        finally:
            tmp_gif.unlink(missing_ok=True)
        self._gif = []
        return self.mp4, self.gif

    def abort(self) -> None:
        """Drop what was written (no file is left)."""
        self._closed = True
        if self._writer is not None:
            self._writer.close()
        self._tmp_mp4.unlink(missing_ok=True)
        self._gif = []

    def __enter__(self) -> EpisodeVideo:
        return self

    def __exit__(self, kind: type[BaseException] | None, err: BaseException | None, tb: TracebackType | None) -> None:
        if kind is None:
            self.close()
        else:
            self.abort()
