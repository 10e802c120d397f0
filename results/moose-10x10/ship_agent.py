"""Copy a trained agent file into the package's shipped agents under a name (issue 6).

    python results/moose-10x10/ship_agent.py runs/moose-ppo/best_model.zip moose-ppo

writes ``src/navrl/agents/shipped/moose-ppo.zip``: the same model, its ``navrl.json`` name set to
``agent:moose-ppo`` so that report tables label it with the policy spec that reruns it
(``navrl eval --policy agent:moose-ppo``), and ``shipped_from`` set to the source file.
"""

from __future__ import annotations

import json
import sys
import zipfile
from pathlib import Path

from navrl.agents.agent_file import META_NAME, SHIPPED_DIR, read_meta


def ship(source: Path, name: str) -> Path:
    meta = read_meta(source)
    meta.update(name=f"agent:{name}", shipped_from=str(source))
    target = SHIPPED_DIR / f"{name}.zip"
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_suffix(".tmp")
    with zipfile.ZipFile(source) as src, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            if item.filename != META_NAME:
                dst.writestr(item, src.read(item.filename))
        dst.writestr(META_NAME, json.dumps(meta, indent=1))
    tmp.replace(target)
    return target


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: ship_agent.py AGENT_FILE NAME")
    print(ship(Path(sys.argv[1]), sys.argv[2]))
