"""The explorable report as one self-contained HTML file (``auxbear report FILE --html``).

The page carries Plotly's offline bundle and the report's payload (``explore.payload``),
each gzip-compressed and base64-encoded, and unpacks them with the browser's own
``DecompressionStream``: about a third of the size of the plain bundle and JSON, and nothing
is fetched, so the file opens offline from disk, by mail or from a repository.
"""

from __future__ import annotations

import base64
import gzip
import html
import json
import os
from importlib import resources
from pathlib import Path

from auxbear.errors import StudyError

TEMPLATE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 1.2em 2em; color: #222; }}
h1 {{ font-size: 1.4em; margin-bottom: 0.2em; }}
h2 {{ font-size: 1.1em; margin: 1em 0 0.3em; }}
table {{ border-collapse: collapse; font-size: 0.85em; }}
td, th {{ border: 1px solid #ccc; padding: 2px 6px; text-align: left; }}
th.sortable {{ cursor: pointer; background: #f2f2f2; }}
tr.case-row {{ cursor: pointer; }}
tr.case-row:hover {{ background: #eef5ff; }}
tr.selected {{ background: #dbe9ff; }}
.side-by-side {{ display: flex; gap: 2em; flex-wrap: wrap; align-items: flex-start; }}
.panels {{ display: grid; grid-template-columns: repeat(2, minmax(320px, 1fr)); gap: 0.5em; }}
.panel {{ height: 380px; }}
#map-plot {{ height: 520px; }}
code, pre {{ background: #f6f6f6; padding: 1px 4px; }}
.note {{ color: #555; font-size: 0.85em; }}
.warn {{ color: #a33; }}
</style>
</head>
<body data-ready="0">
<noscript>This report draws its plots with JavaScript; enable it to see them.</noscript>
<h1>{title}</h1>
<section id="provenance"></section>
<section id="overview"></section>
<section id="detail"></section>
<p class="note" id="display-note"></p>
<script type="application/octet-stream" id="plotly-gz">{plotly}</script>
<script type="application/octet-stream" id="payload-gz">{payload}</script>
<script>
{script}
</script>
</body>
</html>
"""


def packed(data: bytes) -> str:
    return base64.b64encode(gzip.compress(data, compresslevel=9, mtime=0)).decode("ascii")


def plotly_bundle() -> str:
    try:
        from plotly.offline import get_plotlyjs
    except ImportError:
        raise StudyError(
            "--html needs Plotly: pip install 'auxbear[report]' (or pip install plotly)"
        ) from None
    return get_plotlyjs()


KIND_WORDS = {"map": "a basin map", "run": "the cases", "orbit": "a periodic orbit",
              "branch": "a periodic orbit branch"}  # fmt: skip


def page_title(data: dict) -> str:
    """The page's title and heading, a sentence: what the file holds, of which study."""
    what = KIND_WORDS.get(data["kind"], f"a {data['kind']} file")
    study = data["provenance"].get("study_name")
    of = f" of study '{study}'" if study else ""
    return f"auxbear report: {what}{of} ({data['file']})"


def write_page(data: dict, output) -> Path:
    """Write ``data`` (an ``explore.payload``) as a standalone page; returns its path. The
    page is written beside ``output`` and renamed onto it, so a failure leaves no half page."""
    out = Path(output)
    if not out.parent.exists():
        raise StudyError(f"{out.parent}: output directory does not exist; create it")
    if out.is_dir():
        raise StudyError(f"{out}: is a folder; give -o the HTML file to write")
    title = page_title(data)
    script = resources.files("auxbear.report").joinpath("explore.js").read_text()
    text = TEMPLATE.format(
        title=html.escape(title),
        plotly=packed(plotly_bundle().encode()),
        payload=packed(json.dumps(data, separators=(",", ":"), allow_nan=False).encode()),
        script=script,
    )
    part = out.with_name(f".{out.name}.part")
    try:
        part.write_text(text, encoding="utf-8")
        os.replace(part, out)
    except OSError as e:
        part.unlink(missing_ok=True)
        raise StudyError(f"{out}: cannot write the report ({e.strerror})") from None
    return out
