"""Every committed figure reads where paper.md shows it: drawn by its module from the committed CSVs, its smallest
text is at least `figures.style.MIN_TEXT_PX` high once GitHub shrinks the PNG to `figures.style.EMBED_WIDTH`, and
no two series of one axes share a colour, line style and marker. paper.md embeds only committed figures, each on a
line of its own."""

from __future__ import annotations

import importlib
import re
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
from unittest import mock

import matplotlib.figure
import matplotlib.pyplot
import matplotlib.text
import pytest
from matplotlib.colors import to_hex
from matplotlib.container import BarContainer, ErrorbarContainer
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from figures import DRAWN_BY, style

EMBED = re.compile(r"!\[[^\]]*\]\((figures/[^)\s]+\.png)\)")
"""A markdown image of a committed figure, its path captured."""


@dataclass(frozen=True)
class Drawn:
    """One PNG a figure module draws, and the Figure it drew for it."""

    name: str
    width: int
    """Pixels, from the committed PNG's header (0 where no PNG of that name is committed)."""
    dpi: float
    figure: matplotlib.figure.Figure
    """As drawn, its artists in place (not saved again)."""


_DRAWN: dict[str, list[Drawn]] = {}
"""Figure module -> what it drew from the committed results, drawn once per process."""


def png_width(path: Path) -> int:
    """A PNG's width in pixels, from its IHDR chunk."""
    return int.from_bytes(path.read_bytes()[16:20], "big")


@pytest.fixture(scope="module")
def drawings(repo, tmp_path_factory):
    """``drawings(name)``: the figures module ``name`` draws from the committed results, each with the width of its
    committed PNG. Saving is replaced by a record of the figure: rendering every PNG again would cost most of the
    check's time, and the committed PNG's width is the one GitHub shows (tests/test_figures.py checks that the
    figures redraw to the committed bytes' kind)."""
    out = tmp_path_factory.mktemp("figures")

    def draw(name: str) -> list[Drawn]:
        if name not in _DRAWN:
            saved = []

            def recording(fig, path):
                saved.append((Path(path).name, fig))
                return [Path(path)]

            # Imported before the patch: a module first imported under it would bind the patched save for good.
            module = importlib.import_module(f"figures.{name}")
            with mock.patch.object(style, "save", recording), (
                    mock.patch.object(module, "save", recording) if hasattr(module, "save") else nullcontext()):
                paths = module.main(repo / "results", out)
            assert [p.name for p in paths] == [n for n, _ in saved], name
            _DRAWN[name] = [Drawn(png, png_width(repo / "figures" / png) if (repo / "figures" / png).exists() else 0,
                                  style.DPI, fig) for png, fig in saved]
            for _, fig in saved:
                matplotlib.pyplot.close(fig)
        return _DRAWN[name]

    return draw


def texts(fig: matplotlib.figure.Figure) -> list[matplotlib.text.Text]:
    """Every text the figure draws: each visible Text artist with something to say, on a visible axes or none."""
    return [t for t in fig.findobj(matplotlib.text.Text)
            if t.get_visible() and t.get_text().strip() and (t.axes is None or t.axes.get_visible())]


def module_of(png: str) -> str | None:
    """The figure module whose name is the longest prefix of a PNG's name: the one that draws it."""
    found = [name for name in DRAWN_BY if png.removesuffix(".png") == name or png.startswith(f"{name}_")]
    return max(found, key=len) if found else None


def check_text_sizes(png: Drawn) -> None:
    """A text of fontsize points is fontsize * dpi / 72 pixels high in the PNG, and shrinks with it to EMBED_WIDTH
    (`figures.style.embedded_px`): a smaller font or a wider figure fails here. A PNG is at least EMBED_WIDTH wide,
    so that GitHub shows it at the column's full width."""
    assert png.width >= style.EMBED_WIDTH, f"{png.name} is {png.width} px wide: narrower than the column"
    small = sorted((style.embedded_px(t.get_fontsize(), png.width, png.dpi), t.get_fontsize(), t.get_text())
                   for t in texts(png.figure))
    assert small, png.name
    too_small = [f"{text[:40]!r} ({points:g} pt: {px:.1f} px)" for px, points, text in small
                 if px < style.MIN_TEXT_PX]
    assert not too_small, (f"{png.name}, {png.width} px wide, shown at {min(png.width, style.EMBED_WIDTH)} px: "
                           + "; ".join(too_small[:5]))


def series_style(handle) -> tuple | None:
    """(colour, line style, marker) of what a legend entry stands for: a line, the data line of error bars, bars
    or a patch (line style '' and marker '' where they have none); None for anything else."""
    if isinstance(handle, ErrorbarContainer):
        handle = handle.lines[0]
        if handle is None:
            return None
    if isinstance(handle, Line2D):
        return to_hex(handle.get_color()), handle.get_linestyle(), str(handle.get_marker())
    if isinstance(handle, BarContainer):
        handle = handle.patches[0]
    if isinstance(handle, Patch):
        return to_hex(handle.get_facecolor()), "", handle.get_hatch() or ""
    return None


def check_series_styles(png: Drawn) -> None:
    """The series of an axes, its labelled artists (what a legend names), differ in colour, line style or marker;
    so do the entries of a legend the figure draws from handles of its own."""
    groups = []
    for ax in png.figure.axes:
        handles, labels = ax.get_legend_handles_labels()
        groups.append((f"axes {ax.get_title()!r}", dict(zip(labels, handles, strict=True))))
    for legend in png.figure.legends:
        groups.append(("the figure's legend", dict(zip((t.get_text() for t in legend.get_texts()),
                                                       legend.legend_handles, strict=True))))
    for where, series in groups:
        seen: dict[tuple, str] = {}
        for label, handle in series.items():
            key = series_style(handle)
            if key is not None:
                assert key not in seen, f"{png.name}, {where}: {label!r} is drawn as {seen[key]!r} is: {key}"
                seen[key] = label


def check_representation_legend(png: Drawn) -> None:
    """Each learner's entry is its marker in the colour of each of its teachers, the colours its points have."""
    from curgen import catalog
    from curgen.analysis import representation as study
    from figures import representation

    entries = representation.legend_entries()
    for learner in catalog.LEARNERS:
        shown = {(to_hex(h.get_color()), h.get_marker()) for h in entries[learner]}
        teachers = {study.name(learner, shape) for shape in catalog.REPRESENTED}
        drawn = {(to_hex(c.lines[0].get_color()), c.lines[0].get_marker()) for ax in png.figure.axes
                 for c in ax.containers if isinstance(c, ErrorbarContainer) and c.get_label() in teachers}
        assert shown == drawn and len(drawn) == len(catalog.REPRESENTED), learner


@pytest.mark.parametrize("name", list(DRAWN_BY))
def test_each_figure_reads_where_paper_md_shows_it(name, drawings, repo):
    """Each module, drawn once from the committed CSVs (drawing every figure takes most of a minute, so one test a
    module does every check): it draws exactly the committed PNGs named after it, each readable at the embedded
    width, no two of its series alike, and the representation figure's legend as its points are drawn."""
    drawn = drawings(name)
    committed = {path.name for path in (repo / "figures").glob("*.png") if module_of(path.name) == name}
    assert {png.name for png in drawn} == committed, name
    for png in drawn:
        check_text_sizes(png)
        check_series_styles(png)
        if name == "representation":
            check_representation_legend(png)


def test_every_committed_figure_is_named_after_the_module_that_draws_it(repo):
    assert [path.name for path in (repo / "figures").glob("*.png") if module_of(path.name) is None] == []


def test_paper_embeds_only_committed_figures(repo):
    embedded = EMBED.findall((repo / "paper.md").read_text())
    assert embedded
    assert [path for path in embedded if not (repo / path).exists()] == []


def test_paper_embeds_every_figure_alone_on_its_line(repo):
    """One image per line, nothing beside it, so that GitHub shows it at the column's width."""
    lines = [line.strip() for line in (repo / "paper.md").read_text().splitlines() if EMBED.search(line)]
    assert [line for line in lines if not EMBED.fullmatch(line)] == []
    embedded = {EMBED.fullmatch(line).group(1) for line in lines}
    assert embedded == {f"figures/{path.name}" for path in (repo / "figures").glob("*.png")}
