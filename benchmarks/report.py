"""What the benchmarks share: writing their JSON report with the machine it was measured on."""

import json
import platform
from pathlib import Path


def write_report(file: str, report: dict) -> None:
    """Writes ``report`` and the machine's platform string as JSON to ``file`` (making its folder)."""
    out = Path(file)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({**report, "machine": platform.platform()}, indent=2) + "\n")
    print(f"wrote {out}")
