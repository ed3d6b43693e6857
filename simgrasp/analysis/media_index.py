"""``index.html`` of a run folder whose trials saved media: one table row per trial, linking
its picture and video, filterable by outcome, readable offline in any browser (no scripts
or styles fetched from anywhere)."""

from __future__ import annotations

import html
from collections.abc import Sequence
from pathlib import Path

from simgrasp.analysis.record import TrialRecord
from simgrasp.output_paths import write_text_atomically

INDEX_FILE = "index.html"

_PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: sans-serif; margin: 1em; }}
table {{ border-collapse: collapse; }}
td, th {{ border: 1px solid #ccc; padding: 4px 8px; vertical-align: top; }}
img {{ width: 480px; }}
tr.success td.outcome {{ color: #070; }}
tr.failure td.outcome {{ color: #a00; }}
</style></head>
<body>
<h1>{title}</h1>
<p>{count} trials, {successes} successes. Show:
<select id="outcome">
{options}
</select> <span id="shown">{count}</span> shown.</p>
<table id="trials">
<thead><tr><th>object</th><th>trial</th><th>outcome</th><th>score</th><th>picture</th>
<th>video</th></tr></thead>
<tbody>
{rows}
</tbody></table>
<script>
const select = document.getElementById("outcome");
select.addEventListener("change", () => {{
  let shown = 0;
  for (const row of document.querySelectorAll("#trials tbody tr")) {{
    const keep = select.value === "all" || row.dataset.outcome === select.value
      || (select.value === "failure" && row.dataset.outcome !== "success");
    row.style.display = keep ? "" : "none";
    shown += keep;
  }}
  document.getElementById("shown").textContent = shown;
}});
</script>
</body></html>
"""


def outcome_of(row: TrialRecord) -> str:
    """``success``, or the failure's name."""
    return (
        "success"
        if row.failure is None and row.success
        else str(row.failure.value if row.failure is not None else "failure")
    )


def _row_html(row: TrialRecord, run_dir: Path) -> str:
    outcome = outcome_of(row)
    kind = "success" if outcome == "success" else "failure"
    score = "" if row.score is None else f"{row.score:.2f}"
    picture = video = ""
    if row.media is not None:
        stem = html.escape(row.media)
        if (run_dir / f"{row.media}.png").is_file():
            picture = f'<a href="{stem}.png"><img src="{stem}.png" alt="{stem}" loading="lazy"></a>'
        if (run_dir / f"{row.media}.mp4").is_file():
            video = f'<a href="{stem}.mp4">video</a>'
    name = row.object if row.scene is None else f"{row.scene['id']} ({row.object})"
    trial = row.trial if row.scene is None else row.scene["attempt"]
    return (
        f'<tr class="{kind}" data-outcome="{html.escape(outcome)}"><td>{html.escape(name)}</td>'
        f'<td>{trial}</td><td class="outcome">{html.escape(outcome)}</td><td>{score}</td>'
        f"<td>{picture}</td><td>{video}</td></tr>"
    )


def write_media_index(run_dir: Path, rows: Sequence[TrialRecord], title: str) -> Path | None:
    """Write ``run_dir/index.html`` for ``rows`` if any of them saved media; return its path
    (None when none did)."""
    if not any(row.media is not None for row in rows):
        return None
    outcomes = sorted({outcome_of(row) for row in rows} - {"success"})
    choices = ["all", "success", "failure", *outcomes]
    options = "\n".join(
        f'<option value="{html.escape(c)}">{html.escape(c)}</option>' for c in choices
    )
    page = _PAGE.format(
        title=html.escape(title),
        count=len(rows),
        successes=sum(row.success for row in rows),
        options=options,
        rows="\n".join(_row_html(row, run_dir) for row in rows),
    )
    path = Path(run_dir) / INDEX_FILE
    write_text_atomically(path, page)
    return path
