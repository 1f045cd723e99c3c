"""One figure style for every figure limbtrack draws: rc settings, estimator colours, legends, saving.

- ``PUBLICATION``: matplotlib rc settings for print (serif 8 pt, thin lines, no top/right
  spines, constrained layout), applied by ``publication_style()``;
- ``estimator_style(name)``: one colour (and line style, bar hatch, label) per estimator, the
  same in every figure. Known names have fixed colours; an offline smoother ``<base>-rts``
  takes a darker shade of its base estimator's colour with a dashed line and a hatch; any other
  name gets a colour derived from its own characters only (so the same in every run and every
  figure) and kept apart from the fixed ones. The paper's methods are labelled ``(paper)`` and
  drawn heavier;
- ``figure_title(fig, text)``: the figure's title, wrapped to its width rather than cut;
- ``figure_legend(fig)``: one legend for the whole figure, outside the axes (never on the data);
- ``readable_log_axis(axis)``: log ticks labelled as plain numbers (1, 2, 5, 10, 20, ...);
- ``save_figure(fig, path)``: a 300 dpi PNG and a vector PDF beside it, at the figure's own
  size (no tight cropping, so the pixel size is the figure size times the dpi).
"""

from __future__ import annotations

import colorsys
import contextlib
import hashlib
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Sequence

import matplotlib as mpl
import matplotlib.colors as mcolors
import numpy as np
from matplotlib.artist import Artist
from matplotlib.axis import Axis
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.text import Text
from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, NullFormatter

SAVE_DPI = 300
"""Resolution of every saved PNG (dots per inch)."""

PUBLICATION = {
    "font.family": "serif",
    "font.size": 8,
    "axes.titlesize": 8,
    "figure.titlesize": 9,
    "axes.labelsize": 8,
    "legend.fontsize": 7,
    "xtick.labelsize": 7,
    "ytick.labelsize": 7,
    "lines.linewidth": 1.0,
    "axes.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
    "figure.constrained_layout.use": True,
    "savefig.dpi": SAVE_DPI,
    "figure.dpi": 150,  # on screen and in the notebooks; files are saved at SAVE_DPI
    "pdf.fonttype": 42,  # TrueType in the PDF: text stays text for journals' checkers
}
"""Matplotlib rc settings for print (single column 3.5 in, double 7 in)."""

PAPER_SUFFIX = " (paper)"

TRUTH_COLOUR = "black"
KINECT_COLOUR = "#a0a0a0"
"""Colours of the reference traces: the truth and the raw Kinect samples."""

ESTIMATOR_COLOURS = {
    "confidence": "#d62728",                  # the paper's fusion and its variants: reds, pink, purple
    "confidence-kinect-fallback": "#ff9896",
    "confidence-paper-imu": "#e377c2",
    "imu-paper": "#9467bd",
    "bayesian": "#ff7f0e",
    "kalman": "#1f77b4",
    "gated-kalman": "#2ca02c",
    "robust": "#e7ba52",
    "imu-zupt": "#8c564b",
    "kinect-hold": "#17becf",
    "kinect-interp": "#bcbd22",
}
"""The fixed colour of each known estimator (no two alike; see ``MIN_COLOUR_DISTANCE``)."""

SMOOTHER_SUFFIX = "-rts"
SMOOTHER_SHADE = 0.45
"""An offline smoother ``<base>-rts`` is drawn in its base colour mixed this far towards black."""

MIN_COLOUR_DISTANCE = 0.2
"""Least RGB distance (0-1 channels) between a generated colour and every fixed one."""


@dataclass(frozen=True)
class EstimatorStyle:
    """How one estimator is drawn: ``colour`` (hex), ``linestyle``, bar ``hatch``, legend
    ``label`` (``(paper)`` appended for the paper's methods), ``linewidth`` and ``paper``."""

    colour: str
    linestyle: str
    hatch: str | None
    label: str
    linewidth: float
    paper: bool


def paper_methods() -> tuple[str, ...]:
    """The harness's names of the paper's own methods (``evaluation.estimator_runs.PAPER_METHODS``)."""
    from .estimator_runs import PAPER_METHODS

    return tuple(PAPER_METHODS)


def colour_distance(a: str, b: str) -> float:
    """Euclidean distance between two colours in RGB with channels in [0, 1]."""
    return float(np.linalg.norm(np.subtract(mcolors.to_rgb(a), mcolors.to_rgb(b))))


def shade(colour: str, towards_black: float) -> str:
    """``colour`` mixed ``towards_black`` (0-1) of the way to black, as hex."""
    rgb = np.asarray(mcolors.to_rgb(colour)) * (1.0 - towards_black)
    return mcolors.to_hex(rgb)


def generated_colour(name: str) -> str:
    """A colour for an unregistered estimator ``name``, a function of the name alone.

    The hue starts from the name's SHA-256 and steps by the golden ratio until the colour lies at
    least ``MIN_COLOUR_DISTANCE`` from every fixed colour (estimators, truth, Kinect)."""
    fixed = [*ESTIMATOR_COLOURS.values(), TRUTH_COLOUR, KINECT_COLOUR]
    digest = hashlib.sha256(name.encode("utf-8")).digest()
    hue = int.from_bytes(digest[:8], "big") / 2.0 ** 64
    lightness = 0.35 + 0.2 * digest[8] / 255.0
    candidate = fixed[0]
    for _ in range(64):
        candidate = mcolors.to_hex(colorsys.hls_to_rgb(hue, lightness, 0.75))
        if min(colour_distance(candidate, c) for c in fixed) >= MIN_COLOUR_DISTANCE:
            break
        hue = (hue + 0.6180339887) % 1.0
    return candidate


def estimator_colour(name: str) -> str:
    """The colour of estimator ``name`` in every figure (see ``estimator_style``)."""
    if name in ESTIMATOR_COLOURS:
        return ESTIMATOR_COLOURS[name]
    if name.endswith(SMOOTHER_SUFFIX):
        return shade(estimator_colour(name[: -len(SMOOTHER_SUFFIX)]), SMOOTHER_SHADE)
    return generated_colour(name)


def estimator_style(name: str) -> EstimatorStyle:
    """Colour, line style, hatch, label and weight of estimator ``name``, fixed across figures."""
    paper = name in paper_methods()
    smoother = name.endswith(SMOOTHER_SUFFIX)
    return EstimatorStyle(
        colour=estimator_colour(name),
        linestyle="--" if smoother else "-",
        hatch="////" if smoother else None,
        label=name + PAPER_SUFFIX if paper else name,
        linewidth=1.4 if paper else 0.9,
        paper=paper,
    )


@contextlib.contextmanager
def publication_style() -> Iterator[None]:
    """Apply ``PUBLICATION`` to the figures created inside the ``with`` block, then restore
    those settings, and only those.

    Not ``matplotlib.rc_context``: that restores every setting, and the first figure of a
    Jupyter session, which loads the inline backend, turns on ``interactive`` inside the block;
    restoring it would keep every later figure of the notebook from being shown."""
    saved = {key: mpl.rcParams[key] for key in PUBLICATION}
    mpl.rcParams.update(PUBLICATION)
    try:
        yield
    finally:
        mpl.rcParams.update(saved)


def figure_legend(fig: Figure, loc: str = "outside lower center", ncol: int | None = None,
                  axes: Sequence = (), extra: Sequence[tuple[Artist, str]] = ()) -> Legend | None:
    """One legend for ``fig`` outside its axes, the labelled artists of ``axes`` (default every
    axes) each listed once, in the order first drawn, then the ``extra`` (handle, label) pairs.
    ``loc`` is an ``outside`` location of constrained layout; ``ncol`` defaults to one column at
    the right or left, else to as many columns as fit the figure's width."""
    handles, labels = [h for h, _ in extra], [label for _, label in extra]
    for ax in axes or fig.axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.insert(len(handles) - len(extra), handle)
                labels.insert(len(labels) - len(extra), label)
    if not handles:
        return None
    if ncol is None:
        widest = max(len(label) for label in labels)
        fits = int(fig.get_figwidth() * 72 / (mpl.rcParams["legend.fontsize"] * 0.55 * widest + 30))
        ncol = 1 if loc.startswith(("outside right", "outside left")) else max(1, min(len(labels), fits))
    return fig.legend(handles, labels, loc=loc, ncol=ncol)


def figure_title(fig: Figure, text: str) -> Text:
    """``text`` as ``fig``'s title, each paragraph wrapped to the figure's width (never cut)."""
    size = mpl.rcParams["figure.titlesize"]
    size = size if isinstance(size, (int, float)) else mpl.font_manager.FontProperties(size=size).get_size_in_points()
    per_line = max(20, int(fig.get_figwidth() * 72 / (0.55 * size)))
    return fig.suptitle("\n".join(textwrap.fill(part, per_line) for part in text.split("\n")))


def _plain_number(value: float, _pos: int | None = None) -> str:
    return f"{value:g}" if 1e-3 <= abs(value) < 1e6 else f"{value:.0e}"


LOG_TICK_STEPS = ((1.0, 2.0, 5.0), (1.0, 3.0), (1.0,))
"""Major log ticks per decade, densest first; the densest that keeps ``MAX_LOG_TICKS`` is used."""
MAX_LOG_TICKS = 8
LOG_TICK_REACH = 2.0
"""Ticks up to this factor beyond the data are kept: a log axis's margins usually show them."""


def log_ticks(low: float, high: float) -> np.ndarray:
    """Plain major tick values for a log axis over ``low``-``high`` (> 0, reaching ``LOG_TICK_REACH``
    beyond): 1-2-5 steps per decade, or 1-3, or decades, or every n-th decade, whichever is
    densest within ``MAX_LOG_TICKS``."""
    low, high = (low, high) if low > 0 and high > low else (1.0, 10.0)
    first, last = int(np.floor(np.log10(low))), int(np.ceil(np.log10(high)))
    for steps in LOG_TICK_STEPS:
        ticks = np.array([m * 10.0 ** e for e in range(first, last + 1) for m in steps])
        ticks = ticks[(ticks >= low / LOG_TICK_REACH) & (ticks <= high * LOG_TICK_REACH)]
        if len(ticks) <= MAX_LOG_TICKS and len(ticks) >= 2:
            return ticks
    stride = int(np.ceil((last - first + 1) / MAX_LOG_TICKS))
    return 10.0 ** np.arange(first, last + 1, stride)


def readable_log_axis(axis: Axis, low: float, high: float) -> None:
    """Log ticks on ``axis`` labelled as plain numbers (1, 2, 5, 10, 20, ... or 1, 3, 10, 30,
    ...) for data spanning ``low``-``high`` (> 0); minor ticks at every integer multiple, unlabelled."""
    axis.set_major_locator(FixedLocator(log_ticks(low, high)))
    axis.set_major_formatter(FuncFormatter(_plain_number))
    axis.set_minor_locator(LogLocator(base=10.0, subs=np.arange(2, 10) * 1.0))
    axis.set_minor_formatter(NullFormatter())


def save_figure(fig: Figure, path: str | Path,
                write: Callable[[Path, Callable[[Path], None]], None] | None = None) -> list[Path]:
    """Save ``fig`` as ``path`` with suffix ``.png`` (``SAVE_DPI``) and ``.pdf`` (vector) beside it.

    ``write(path, writer)``, when given, writes one file (e.g. under a temporary name then
    renamed); by default ``writer(path)`` is called directly. Returns ``[png, pdf]``."""
    png = Path(path).with_suffix(".png")
    pdf = png.with_suffix(".pdf")
    write = write or (lambda target, writer: writer(target))
    write(png, lambda target: fig.savefig(target, format="png", dpi=SAVE_DPI))
    write(pdf, lambda target: fig.savefig(target, format="pdf"))
    return [png, pdf]


__all__ = [
    "SAVE_DPI", "PUBLICATION", "PAPER_SUFFIX", "TRUTH_COLOUR", "KINECT_COLOUR", "ESTIMATOR_COLOURS",
    "SMOOTHER_SUFFIX", "MIN_COLOUR_DISTANCE", "EstimatorStyle", "paper_methods", "colour_distance", "shade",
    "generated_colour", "estimator_colour", "estimator_style", "publication_style", "figure_legend", "figure_title",
    "LOG_TICK_STEPS", "MAX_LOG_TICKS", "log_ticks", "readable_log_axis", "save_figure",
]
