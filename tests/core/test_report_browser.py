"""``report.html`` opened in a real headless browser (Debian's chromium), offline.

The page is loaded from a file with the network switched off; a small script, added to a
copy of the page for the test only, writes the state of every ``<img>`` into the DOM
after the load event, and ``--dump-dom`` returns it. Every image must have decoded
(``complete`` and ``naturalWidth > 0``). A screenshot of the page must be written, too.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess

import pytest
from _core_helpers import step_study

from uqcore.plotting import model_units, render_figures
from uqcore.report import write_report
from uqcore.study.config import parse_study
from uqcore.study.results import read_results
from uqcore.study.runner import run_study

BROWSER = next(
    (b for b in ("chromium", "chromium-browser", "google-chrome") if shutil.which(b)), None
)
pytestmark = pytest.mark.skipif(
    BROWSER is None,
    reason="no chromium on PATH (Debian: apt-get install -y chromium; .ci/run installs it)",
)

CHECK = """<script>
window.addEventListener("load", () => {
  const out = document.createElement("pre");
  out.id = "img-check";
  out.textContent = JSON.stringify([...document.images].map(
    (im) => ({complete: im.complete, width: im.naturalWidth, height: im.naturalHeight})));
  document.body.appendChild(out);
});
</script>"""


def _browser(tmp_path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [
            str(BROWSER),
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--proxy-server=127.0.0.1:9",  # offline: any fetch would fail
            f"--user-data-dir={tmp_path / 'profile'}",
            *args,
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def test_report_renders_in_a_headless_browser_with_every_image_decoded(tmp_path):
    run = tmp_path / "run"
    run_study(parse_study(step_study()), run)
    results = read_results(run)
    figures = render_figures(results, run)
    page = write_report(results, run, figures, model_units(results))

    probe = tmp_path / "probe.html"
    probe.write_text(page.read_text().replace("</body>", CHECK + "</body>"))
    done = _browser(tmp_path, "--virtual-time-budget=10000", "--dump-dom", probe.as_uri())
    found = re.search(r'<pre id="img-check">([^<]*)</pre>', done.stdout)
    assert found, (done.returncode, done.stderr[-2000:])
    images = json.loads(found[1])
    assert len(images) == len(figures) >= 5
    assert all(im["complete"] and im["width"] > 0 and im["height"] > 0 for im in images), images

    shot = tmp_path / "page.png"
    _browser(tmp_path, "--window-size=1280,3000", f"--screenshot={shot}", page.as_uri())
    assert shot.is_file() and shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
