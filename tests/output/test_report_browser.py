"""The reproduction report rendered in headless Chromium: the page is not blank and every
embedded figure decodes.

The report carries a small inline script that, once the page has loaded, sets
``data-images-loaded`` (images with ``naturalWidth > 0``) and ``data-images-total`` on
``<body>``; Chromium's ``--dump-dom`` shows them. Chromium decodes a truncated PNG as far as
it goes, so this catches images that do not decode at all; truncated files are caught by the
PNG checks of test_reproduce.py.

Needs the Debian package ``chromium`` (installed by .ci/run); skipped without it.
"""

from __future__ import annotations

import base64
import os
import shutil
import signal
import subprocess
import tempfile
from html.parser import HTMLParser
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from regensus.output.figures import FigureOutput  # noqa: E402
from regensus.parameters import ParameterSet  # noqa: E402
from regensus.output.report import render_report  # noqa: E402
from regensus.output.reproduce import REPRODUCED_FIGURES  # noqa: E402
from regensus.output.claims import Claim  # noqa: E402


def _find_chromium() -> str | None:
    for candidate in (shutil.which("chromium"), "/usr/bin/chromium", shutil.which("chromium-browser")):
        if candidate and os.path.isfile(candidate) and os.access(candidate, os.X_OK):
            return candidate
    return None


CHROMIUM = _find_chromium()
pytestmark = pytest.mark.skipif(
    CHROMIUM is None,
    reason="headless Chromium not found (no 'chromium' on PATH or /usr/bin/chromium); install the "
           "Debian package: apt-get install chromium (as .ci/run does)")

TIMEOUT_S = 120


def run_chromium(workdir: Path, *args: str) -> subprocess.CompletedProcess:
    """Run headless Chromium with a fresh profile and no network services; kill it on timeout."""
    profile = tempfile.mkdtemp(dir=workdir, prefix="chromium-profile-")
    command = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
               "--no-first-run", "--disable-background-networking", "--disable-component-update",
               "--disable-sync", "--disable-extensions", f"--user-data-dir={profile}", *args]
    env = {**os.environ, "HOME": profile}
    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail(f"chromium did not finish within {TIMEOUT_S} s: {' '.join(command)}")
    finally:
        try:  # helper processes of this chromium only (its own session), if any outlived it
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
    assert proc.returncode == 0, f"chromium exited with {proc.returncode}:\n{err[-3000:]}"
    return subprocess.CompletedProcess(command, proc.returncode, out, err)


def screenshot(page: Path, workdir: Path, size=(1280, 4000)) -> np.ndarray:
    png = workdir / f"{page.stem}-screenshot.png"
    run_chromium(workdir, f"--screenshot={png}", f"--window-size={size[0]},{size[1]}",
                 page.resolve().as_uri())
    assert png.is_file() and png.stat().st_size > 0, "chromium wrote no screenshot"
    return matplotlib.image.imread(png)


def blank_reason(image: np.ndarray) -> str | None:
    """Why a screenshot looks blank, or None: (almost) no variation, or one colour nearly everywhere."""
    rgb = np.asarray(image[..., :3], dtype=float)
    std = float(rgb.std())
    codes = np.round(rgb * 255).astype(np.int64) @ np.array([65536, 256, 1])
    _, counts = np.unique(codes, return_counts=True)
    dominant = counts.max() / codes.size
    if std < 0.02:
        return f"pixel standard deviation {std:.4f} < 0.02"
    if dominant > 0.995:
        return f"{100 * dominant:.2f} % of the pixels have one colour"
    return None


class _BodyAttributes(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.body: dict | None = None
        self.images = 0

    def handle_starttag(self, tag, attrs):
        if tag == "body" and self.body is None:
            self.body = dict(attrs)
        elif tag == "img":
            self.images += 1


def loaded_images(page: Path, workdir: Path) -> tuple[int, int, int]:
    """(images decoded, images counted by the page's script, <img> tags) after the page loaded."""
    result = run_chromium(workdir, "--virtual-time-budget=5000", "--dump-dom", page.resolve().as_uri())
    parser = _BodyAttributes()
    parser.feed(result.stdout)
    assert parser.body is not None, f"no <body> in the dumped DOM:\n{result.stdout[:500]}"
    attrs = parser.body
    assert "data-images-loaded" in attrs and "data-images-total" in attrs, (
        f"the report's load script did not run (body attributes {attrs})")
    return int(attrs["data-images-loaded"]), int(attrs["data-images-total"]), parser.images


# --- the report of a real (small) run ----------------------------------------------------------

@pytest.fixture(scope="module")
def report_page(reproduce_run) -> Path:
    assert reproduce_run.code == 0, reproduce_run.stderr
    return reproduce_run.out / "report.html"


def test_report_screenshot_is_not_blank(report_page, tmp_path):
    image = screenshot(report_page, tmp_path)
    assert image.shape[:2] == (4000, 1280)
    reason = blank_reason(image)
    assert reason is None, f"the report renders blank: {reason}"
    top = image[:300, :, :3]  # the title and the first paragraph
    assert blank_reason(top) is None, "nothing drawn at the top of the page"
    rgb = image[..., :3]
    colourful = (rgb.max(axis=2) - rgb.min(axis=2)) > 0.25
    assert colourful.mean() > 1e-3, "no coloured pixels: neither verdict colours nor plots drawn"


def test_blank_page_is_detected(tmp_path):
    page = tmp_path / "blank.html"
    page.write_text("<!DOCTYPE html><html><head><meta charset='utf-8'></head><body></body></html>")
    assert blank_reason(screenshot(page, tmp_path, size=(800, 600))) is not None


def test_every_figure_of_the_report_loads(report_page, tmp_path):
    loaded, total, tags = loaded_images(report_page, tmp_path)
    assert tags == len(REPRODUCED_FIGURES)
    assert total == len(REPRODUCED_FIGURES)
    assert loaded == total, f"{total - loaded} of {total} figures did not load"


def test_corrupted_figure_in_the_real_report_is_detected(report_page, tmp_path):
    text = report_page.read_text(encoding="utf-8")
    marker = "src=\"data:image/png;base64,"
    start = text.index(marker, text.index("<figure id='fig10'>")) + len(marker)
    end = text.index('"', start)
    junk = base64.b64encode(b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 8).decode("ascii")
    page = tmp_path / "report-corrupted.html"
    page.write_text(text[:start] + junk + text[end:], encoding="utf-8")
    loaded, total, _ = loaded_images(page, tmp_path)
    assert (loaded, total) == (len(REPRODUCED_FIGURES) - 1, len(REPRODUCED_FIGURES))


# --- a small report made here: two good figures and one that does not decode -------------------

def _png(path: Path, colour: str) -> Path:
    fig, ax = plt.subplots(figsize=(3, 2), dpi=60)
    ax.plot([0, 1, 2], [0, 1, 0], color=colour)
    fig.savefig(path)
    plt.close(fig)
    return path


@pytest.mark.parametrize("corruption", ["garbage after the signature", "one header byte flipped",
                                        "empty file"])
def test_render_report_with_a_broken_image_is_detected(tmp_path, corruption):
    good = [_png(tmp_path / "fig01.png", "tab:blue"), _png(tmp_path / "fig02.png", "tab:red")]
    data = (tmp_path / "fig01.png").read_bytes()
    broken = {
        "garbage after the signature": data[:8] + bytes(range(256)) * 8,
        "one header byte flipped": data[:16] + bytes([data[16] ^ 0xFF]) + data[17:],
        "empty file": b"",
    }[corruption]
    bad = tmp_path / "fig03.png"
    bad.write_bytes(broken)
    figures = [FigureOutput(k + 1, png, png.with_suffix(".svg"), png.with_suffix(".csv"),
                            f"Fig. {k + 1}: test figure.", {})
               for k, png in enumerate(good + [bad])]
    claims = [Claim("k", "A claim.", "a quantity", "1", "a rule", "holds", "", {})]
    html = render_report(ParameterSet(), figures, claims, {"command": "test"})
    page = tmp_path / "report.html"
    page.write_text(html, encoding="utf-8")
    assert loaded_images(page, tmp_path) == (2, 3, 3)

    # and the same report with the image intact loads completely
    bad.write_bytes(data)
    page.write_text(render_report(ParameterSet(), figures, claims, {"command": "test"}),
                    encoding="utf-8")
    assert loaded_images(page, tmp_path) == (3, 3, 3)
