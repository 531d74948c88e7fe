"""Write config/README.md from the config schema, so every key is documented exactly once.

python -m flockpipe.configdoc            # rewrite config/README.md
python -m flockpipe.configdoc --check    # exit 1 if it is out of date
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
CONFIG = ROOT / "config" / "config.yaml"
OUT = ROOT / "config" / "README.md"

INTRO = """# Configuration

`config/config.yaml` is the paper's experiment; `config/test.yaml` is a small version used by CI
(`snakemake -j2 all --configfile config/test.yaml` applies it on top). The Snakefile validates
the merged config against `workflow/schemas/config.schema.yaml` (types, ranges, unknown keys) and
then `flockpipe.configcheck` (cross-key rules: k < N, k_start < n_steps, ...), before any job runs.

This page is generated from the schema by `python -m flockpipe.configdoc`; edit the schema's
descriptions, not this file.

## How the controller gains were chosen

K_u, K_w, k_mig and k_nav were chosen once, before any comparison between models, by a sweep of
uM-A with kinematics (60 settings, 20 runs, N in {4, 10, 20, 40, 100}, both trajectories),
confirmed in sub-uM, against criteria fixed beforehand, in order: (1) one connected group
(1.5 m links) at the last step in at least 19 of 20 runs at every N, (2) the flock centroid within
0.3 m of p_ref(t) on the figure eight (mean over k >= 400), (3) the least compressed flock (largest
M_d at N = 20). Without navigational feedback (k_nav = 0) no setting keeps N = 100 together (0 of
20 runs). K_u = 0.6, K_w = 2, k_mig = 2, k_nav = 0.1 passes (1) and (2) in uM-A and is the least
compressed of those that do; sub-uM confirms (1) in every cell, but its centroid lags p_ref by
0.37-0.82 m from N = 10 on. The tables and the commands:
[docs/gain-sweep.md](../docs/gain-sweep.md).

## Keys
"""


def _rows(node: dict[str, Any], config: Any, prefix: str = "") -> list[str]:
    rows = []
    for key, spec in node.get("properties", {}).items():
        name = f"{prefix}{key}"
        value = config.get(key) if isinstance(config, dict) else None
        if spec.get("type") == "object":
            desc = " ".join(str(spec.get("description", "")).split())
            if desc:
                rows.append(f"| `{name}` | section | | {desc} |")
            rows.extend(_rows(spec, value, name + "."))
            continue
        kind = spec.get("type", "")
        if isinstance(kind, list):  # e.g. ["integer", "null"]
            kind = " or ".join(kind)
        if kind == "array":
            kind = f"list of {spec.get('items', {}).get('type', '')}"
        bounds = []
        for word, sym in (
            ("minimum", ">="),
            ("exclusiveMinimum", ">"),
            ("maximum", "<="),
            ("exclusiveMaximum", "<"),
        ):
            if word in spec:
                bounds.append(f"{sym} {spec[word]}")
        enum = spec.get("enum") or spec.get("items", {}).get("enum")
        if enum:
            bounds.append("one of " + ", ".join(map(str, enum)))
        desc = " ".join(str(spec.get("description", "")).split())
        shown = "null" if value is None else value  # as the YAML file writes it
        rows.append(f"| `{name}` | {kind} {'; '.join(bounds)} | `{shown}` | {desc} |")
    return rows


def render() -> str:
    schema = yaml.safe_load(SCHEMA.read_text())
    config = yaml.safe_load(CONFIG.read_text())
    lines = [INTRO, "| key | type and range | paper value | meaning |", "|---|---|---|---|"]
    lines += _rows(schema, config)
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    text = render()
    if "--check" in argv:
        if not OUT.exists() or OUT.read_text() != text:
            print(f"{OUT} is out of date: run python -m flockpipe.configdoc", file=sys.stderr)
            return 1
        return 0
    OUT.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
