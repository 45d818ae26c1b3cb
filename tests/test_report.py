"""Figure formats of ``run`` (--fig-format, --dpi) and report.html, rendered by a real browser."""

from __future__ import annotations

import re
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import flightsim
from flightsim import cli
from flightsim.resources import scenarios_dir

# A 6 s LQR altitude step on the thesis's linear models: two runs, one figure each (~3 s).
DOC: dict[str, Any] = flightsim.load_scenario(scenarios_dir() / "lqr_linear_thesis.yaml"
                                              ).replace(duration_s=6.0).to_dict()
FIGURES = ["linear-lqi", "linear-lqr"]
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def _browser() -> str | None:
    return next((path for name in BROWSERS if (path := shutil.which(name))), None)


@pytest.fixture(scope="module")
def png_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("png")
    return flightsim.run(DOC, out=out, quiet=True).folder


def test_pdf_and_svg_figures_are_real_pdf_and_svg(tmp_path: Path) -> None:
    pdf = flightsim.run(DOC, out=tmp_path / "pdf", quiet=True, fig_format="pdf").folder
    for name in FIGURES:
        assert (pdf / f"{name}.pdf").read_bytes().startswith(b"%PDF-")
        assert not (pdf / f"{name}.png").exists()
    assert cli.main(["run", "lqr_linear_thesis", "--out", str(tmp_path / "svg"),
                     "--fig-format", "svg", "--jobs", "1"]) in (0, 1)
    svg = tmp_path / "svg" / "lqr_linear_thesis"
    for name in FIGURES:
        root = ET.parse(svg / f"{name}.svg").getroot()
        assert root.tag == "{http://www.w3.org/2000/svg}svg"
    page = (svg / "report.html").read_text()
    assert page.count("<svg") >= len(FIGURES)  # inline, not a link to the file


def test_png_resolution_follows_dpi(tmp_path: Path, png_run: Path) -> None:
    def size(path: Path) -> tuple[int, int]:
        data = path.read_bytes()
        return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")

    fine = flightsim.run(DOC, out=tmp_path, quiet=True, dpi=75).folder
    default_w, default_h = size(png_run / "linear-lqr.png")
    w, h = size(fine / "linear-lqr.png")
    assert (default_w, default_h) == (round(w * 2), round(h * 2))  # 150 dpi is the default


def test_bad_figure_options_are_one_line_errors(tmp_path: Path, capsys: Any) -> None:
    with pytest.raises(flightsim.FlightsimError, match="unknown figure format 'gif'"):
        flightsim.run(DOC, out=tmp_path, fig_format="gif")
    with pytest.raises(SystemExit) as exc:
        cli.main(["run", "lqr_linear_thesis", "--dpi", "0"])
    assert exc.value.code == 2 and "--dpi" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_report_is_self_contained_with_the_table_and_the_figures(png_run: Path) -> None:
    page = (png_run / "report.html").read_text()
    assert "lqr_linear_thesis" in page and "<table>" in page
    for name in FIGURES:
        assert name in page
    assert page.count('src="data:image/png;base64,') == len(FIGURES)
    # no other file and no network: every src/href is a data: URI
    assert all(ref.startswith("data:") for ref in re.findall(r'(?:src|href)="([^"]*)"', page))


def test_report_without_plots_has_the_table_and_says_so(tmp_path: Path) -> None:
    folder = flightsim.run(DOC, out=tmp_path, quiet=True, plots=False).folder
    page = (folder / "report.html").read_text()
    assert "Figures were not drawn" in page and "linear-lqr" in page and "<img" not in page


def _screenshot(browser: str, page: Path, shot: Path) -> np.ndarray:
    from matplotlib.image import imread

    subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                    f"--screenshot={shot}", "--window-size=1200,1600", page.as_uri()],
                   check=True, capture_output=True, timeout=120)
    return np.asarray(imread(shot))[..., :3]


def _inked(image: np.ndarray) -> np.ndarray:
    """Pixels that are not (nearly) white: anything drawn."""
    return image.min(axis=2) < 0.97


def _busy_rows(image: np.ndarray) -> np.ndarray:
    """Rows of the screenshot with drawn content."""
    return np.flatnonzero(_inked(image).sum(axis=1) > 0)


@pytest.mark.skipif(_browser() is None, reason="no headless Chromium or Chrome installed "
                    "(chromium, chromium-browser or google-chrome on the PATH)")
def test_report_renders_its_figures_in_headless_chromium(png_run: Path, tmp_path: Path) -> None:
    browser = _browser()
    assert browser is not None
    page = png_run / "report.html"
    full = _screenshot(browser, page, tmp_path / "full.png")
    assert full.std() > 0.05  # not a blank page
    # The same page with its figures taken out: only the title and the table are drawn.
    bare_page = tmp_path / "bare.html"
    bare_page.write_text(re.sub(r"<img [^>]*>", "", page.read_text()))
    bare = _screenshot(browser, bare_page, tmp_path / "bare.png")
    table_end = _busy_rows(bare).max()
    below = full[table_end + 20:]
    assert _busy_rows(below).size > 400  # the figures fill hundreds of rows under the table
    assert _inked(below).mean() > 0.02  # lines, axes and text, not a blank frame
    colours = np.unique((below * 255).astype(np.uint8).reshape(-1, 3), axis=0)
    assert len(colours) > 50  # lines of several colours and anti-aliasing, not a flat box
    assert _busy_rows(bare[table_end + 20:]).size == 0  # and without them nothing is there
