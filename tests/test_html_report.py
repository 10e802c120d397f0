"""``navrl report`` (issue 22, part 3): an evaluation folder and a training folder as one HTML file, checked
in a real browser (headless Debian Chromium driven by Playwright): no console errors, sortable tables,
inline video, and a replay canvas that is not blank after scrubbing. The screenshot stays in tmp_path."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from navrl.cli.evaluate import _terrain_lookup
from navrl.eval.evaluate import evaluate
from navrl.eval.html_report import build_report, success_intervals, write_html_report
from navrl.eval.report import write_report
from navrl.eval.test_sets import draw_test_set
from navrl.policies import make_policy


def _chromium() -> str | None:
    """The system Chromium; installed from the Debian packages where missing (root with apt-get only)."""
    for name in ("chromium", "chromium-browser"):
        if shutil.which(name):
            return shutil.which(name)
    if hasattr(os, "geteuid") and os.geteuid() == 0 and shutil.which("apt-get"):
        subprocess.run(["apt-get", "install", "-y", "-qq", "chromium"], capture_output=True, timeout=900, check=False)
    return shutil.which("chromium")


@pytest.fixture(scope="module")
def folders(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real evaluation (two planners, three cases, paths of two), a training log and a GIF beside it."""
    root = tmp_path_factory.mktemp("report")
    test_set = draw_test_set("rough-terrain-100", name="tiny", world_seed=3, case_seed=3, worlds=1, cases_per_world=3)
    evaluations = [
        evaluate(make_policy(spec)[0], test_set, sensing=sensing, trajectories=2)
        for spec, sensing in (("greedy", "zero"), ("potential-field", "zero"))
    ]
    write_report(root / "eval", evaluations, test_set=test_set, command="test", terrain_of=_terrain_lookup(test_set))
    from PIL import Image

    (root / "eval" / "videos" / "greedy").mkdir(parents=True)
    frames = [Image.fromarray(np.full((32, 48, 3), (40 * k, 90, 160), np.uint8)) for k in range(4)]
    frames[0].save(root / "eval" / "videos" / "greedy" / "case-0.gif", save_all=True, append_images=frames[1:])
    run = root / "run"
    run.mkdir()
    lines = ["time/total_timesteps,rollout/ep_rew_mean,rollout/success_rate,eval/success_rate"]
    lines += [f"{1000 * k},{k * 1.5},{k / 10},{'' if k % 3 else k / 10}" for k in range(1, 10)]
    (run / "progress.csv").write_text("\n".join(lines) + "\n")
    (run / "config.yaml").write_text("config: {algo: ppo}\n")
    return root


def test_the_report_holds_every_part(folders: Path) -> None:
    episodes = [json.loads(line) for line in (folders / "eval" / "episodes.jsonl").read_text().splitlines()]
    bars = success_intervals(episodes)
    assert [b["cases"] for b in bars] == [3, 3]
    for bar in bars:
        assert bar["low"] <= bar["rate"] <= bar["high"]
    replays = json.loads((folders / "eval" / "replays.json").read_text())
    case = replays["cases"]["0"]
    assert case["map"]["png"].startswith("data:image/png;base64,") and len(case["runs"]) == 2
    record = next(e for e in episodes if e["case"] == 0 and e["method"] == "greedy")
    assert len(case["runs"][0]["xy_cm"]) == 2 * (record["steps"] + 1)  # the start, then every step
    page = build_report(folders)
    assert page.count("<section") == 2 and "Training curves" in page and "data:image/gif;base64," in page
    assert "http://" not in page and "https://" not in page  # self-contained
    with pytest.raises(ValueError, match="holds no evaluation"):
        build_report(folders / "eval" / "videos")


def test_the_report_works_in_a_real_browser(folders: Path, tmp_path: Path) -> None:
    playwright = pytest.importorskip(
        "playwright.sync_api", reason="playwright is in navrl[report] (make test installs it)"
    )
    chromium = _chromium()
    if chromium is None:
        pytest.skip("no Chromium: `apt-get install -y chromium` (the Makefile does it) failed or is not possible here")
    path = write_html_report(folders, tmp_path / "report.html")
    errors: list[str] = []
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1200, "height": 1400})
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(path.as_uri())
        page.wait_for_function(
            "window.navrlReplays && window.navrlReplays.length === 1 && window.navrlReplays[0].image"
        )

        pixels = (
            "() => { const c = document.querySelector('.replay canvas');"
            " const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;"
            " return Array.from(d.filter((_, i) => i % 28 < 4)); }"
        )  # every 7th pixel's RGBA
        before = np.array(page.evaluate(pixels), np.uint8).reshape(-1, 4)
        page.eval_on_selector(
            ".replay input[type=range]", "s => { s.value = s.max; s.dispatchEvent(new Event('input')); }"
        )
        after = np.array(page.evaluate(pixels), np.uint8).reshape(-1, 4)
        assert page.inner_text(".replay .step").startswith("step ") and page.inner_text(".replay .step") != "step 0 / 0"
        assert len({tuple(px) for px in after}) > 50  # the height map, the trails and the markers, not a blank canvas
        assert (before != after).any(axis=1).sum() > 3  # the robots moved along their trails
        page.click("table.sortable th:nth-child(2)")
        first = page.eval_on_selector("table.sortable tbody", "b => b.rows[0].cells[1].textContent")
        values = page.eval_on_selector_all(
            "table.sortable >> nth=0 >> tbody tr td:nth-child(2)", "c => c.map(x => x.textContent)"
        )
        assert first == min(values, key=float)
        assert page.eval_on_selector(".media img", "i => i.naturalWidth") == 48  # the GIF, inlined
        page.screenshot(path=str(tmp_path / "report.png"), full_page=True)
        browser.close()
    assert errors == []
    assert (tmp_path / "report.png").stat().st_size > 10_000
    if os.environ.get("NAVRL_SCREENSHOT_DIR"):  # the docs' picture: NAVRL_SCREENSHOT_DIR=docs/assets pytest ...
        shutil.copy(tmp_path / "report.png", Path(os.environ["NAVRL_SCREENSHOT_DIR"]) / "report-screenshot.png")
