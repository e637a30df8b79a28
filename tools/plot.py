#!/usr/bin/python3
"""Draws the figures that `lode plot` describes.

`lode plot` does all the physics (reading the dataset, evaluating fitted models, the
three-fold symmetry of the deviatoric plane) and writes a figure specification as JSON;
this script only draws it, with Debian's matplotlib:

    /usr/bin/python3 tools/plot.py SPEC.json

Specification: {"out_dir": DIR, "format": "png"|"svg"|"pdf", "figures": [FIGURE, ...]}
FIGURE: {"name", "kind": "xy"|"polar", "title", "xlabel", "ylabel", "xscale", "note",
         "legend" (matplotlib loc), "legend_ncol", "xlim"?, "ylim"?, "hline"?,
         "series": [{"label", "x", "y", "yerr"?, "style": "points"|"line"|"band"|"key",
                     "y2"? (band upper edge), "y_lo"?, "y_hi"? (line: shaded band between
                     them, the 1-sigma band of a fitted curve), "group"?, "color"?, "marker"?,
                     "ls"?, "lw"?, "open"? (hollow markers), "connect"? (thin line through
                     points)}]}
An empty label means no legend entry; a "key" is a legend entry only (text, no mark). Bands
of lines are drawn under the curves without legend entry (the spec adds a "band" series as
their key).
For "polar", x is the polar angle in radians and y the radius.
Exit codes: 0 ok, 3 matplotlib/numpy missing (message says how to install), 1 other error.
"""

import json
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
except ImportError:  # pragma: no cover - depends on the machine
    sys.stderr.write(
        "lode plot: matplotlib is not available to %s.\n"
        "Install Debian's package and use Debian's interpreter:\n"
        "  apt-get install -y python3-matplotlib python3-numpy\n" % sys.executable
    )
    sys.exit(3)

# Single-column figure width of a physics journal (3.4 in), readable fonts.
COLUMN_WIDTH_IN = 3.4
plt.rcParams.update(
    {
        "font.size": 8,
        "axes.labelsize": 8,
        "legend.fontsize": 6.5,
        "xtick.labelsize": 7,
        "ytick.labelsize": 7,
        "lines.linewidth": 1.2,
        "lines.markersize": 3.5,
        "savefig.dpi": 300,
        # SVG keeps text as text (editable in Inkscape/Illustrator), not as paths.
        "svg.fonttype": "none",
    }
)
# Line styles beyond matplotlib's four names.
LINESTYLES = {"dashdotdot": (0, (4, 1.2, 1, 1.2, 1, 1.2))}

# Opacity of shaded bands (light: bands of several curves overlap).
BAND_ALPHA = 0.15

MARKERS = ["o", "s", "^", "v", "D", "P", "X", "<", ">"]


def draw_xy(ax, fig_spec):
    colors = {}
    for i, s in enumerate(fig_spec["series"]):
        group = s.get("group", s.get("label", str(i)))
        if group not in colors:
            colors[group] = "C%d" % (len(colors) % 10)
        color = s.get("color", colors[group])
        style = s.get("style", "points")
        x, y = s["x"], s["y"]
        if style == "line":
            ls = s.get("ls", "-")
            ax.plot(x, y, color=color, label=s.get("label") or None, lw=s.get("lw", 1.2),
                    ls=LINESTYLES.get(ls, ls))
            if "y_lo" in s and "y_hi" in s:
                ax.fill_between(x, s["y_lo"], s["y_hi"], color=color, alpha=BAND_ALPHA, lw=0,
                                zorder=1)
        elif style == "key":
            ax.plot([], [], color="none", label=s.get("label") or None)
        elif style == "band":
            ax.fill_between(x, y, s["y2"], color=color, alpha=BAND_ALPHA, lw=0,
                            label=s.get("label") or None)
        else:
            marker = MARKERS[i % len(MARKERS)] if "marker" not in s else s["marker"]
            yerr = s.get("yerr")
            # Hide error bars smaller than the marker would only clutter; matplotlib draws
            # zero-length bars as caps on the marker, so drop an all-zero yerr.
            if yerr is not None and not any(e > 0 for e in yerr):
                yerr = None
            fmt = marker + ("-" if s.get("connect") else "")
            ax.errorbar(x, y, yerr=yerr, fmt=fmt, color=color, label=s.get("label") or None,
                        capsize=1.5, elinewidth=0.7, lw=0.6,
                        mfc="white" if s.get("open") else color, zorder=3)
    if fig_spec.get("xscale"):
        ax.set_xscale(fig_spec["xscale"])
    if fig_spec.get("xlim"):
        ax.set_xlim(*fig_spec["xlim"])
    if fig_spec.get("ylim"):
        ax.set_ylim(*fig_spec["ylim"])
    if fig_spec.get("hline") is not None:
        ax.axhline(fig_spec["hline"], color="0.6", lw=0.6, ls=":")
    if fig_spec.get("xticks"):
        ax.set_xticks([t[0] for t in fig_spec["xticks"]])
        ax.set_xticklabels([t[1] for t in fig_spec["xticks"]])
    ax.set_xlabel(fig_spec.get("xlabel", ""))
    ax.set_ylabel(fig_spec.get("ylabel", ""))
    ax.grid(True, lw=0.3, alpha=0.5)


def draw_polar(ax, fig_spec):
    draw_xy(ax, dict(fig_spec, xlabel="", ylabel="", xscale=None))
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    # Label the meridians: TXC at the top and every 120 degrees, TXE opposite.
    ticks = [0, 60, 120, 180, 240, 300]
    labels = ["TXC", "TXE", "TXC", "TXE", "TXC", "TXE"]
    ax.set_xticks([t * 3.141592653589793 / 180 for t in ticks])
    ax.set_xticklabels(labels)
    # Few radial labels, small and grey, along the pure-shear direction between TXE and TXC.
    ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
    ax.set_rlabel_position(90)
    ax.tick_params(axis="y", labelsize=5.5, labelcolor="0.35")


def lift_radial_labels(fig, ax):
    """Redraws the radial tick labels as text above the data, on white (an axis draws its
    labels together with its grid, under the markers)."""
    fig.canvas.draw()
    lo, hi = ax.get_ylim()
    theta = ax.get_rlabel_position() * 3.141592653589793 / 180
    for r, label in zip(ax.get_yticks(), ax.get_yticklabels()):
        if lo <= r <= hi and label.get_text():
            ax.text(theta, r, label.get_text(), fontsize=5.5, color="0.35", ha="center",
                    va="center", zorder=10,
                    bbox=dict(facecolor="white", edgecolor="none", alpha=0.85, pad=0.6))
    ax.yaxis.set_major_formatter(matplotlib.ticker.NullFormatter())


def figure_box(fig, artist):
    """The artist's drawn extent (with its tick labels for an axes) in figure coordinates."""
    fig.canvas.draw()
    box = artist.get_tightbbox(fig.canvas.get_renderer())
    return box.transformed(fig.transFigure.inverted())


def main(argv):
    if len(argv) != 2:
        sys.stderr.write("usage: plot.py SPEC.json\n")
        return 2
    with open(argv[1], encoding="utf-8") as f:
        spec = json.load(f)
    out_dir = spec["out_dir"]
    fmt = spec.get("format", "png")
    os.makedirs(out_dir, exist_ok=True)
    for fig_spec in spec["figures"]:
        polar = fig_spec.get("kind") == "polar"
        height = COLUMN_WIDTH_IN * (1.0 if polar else 0.78)
        labelled = sum(1 for s in fig_spec["series"] if s.get("label"))
        below = fig_spec.get("legend") == "below" and labelled > 0
        ncol = fig_spec.get("legend_ncol", 1)
        note_in = 0.12 if fig_spec.get("note") else 0.0
        # A legend under the axes gets its own strip so that it never hides data.
        legend_in = (0.125 * -(-labelled // ncol) + 0.06) if below else 0.0
        if below and polar:  # tight_layout ignores the angle labels outside a polar axes
            legend_in += 0.12
        height += legend_in
        fig = plt.figure(figsize=(COLUMN_WIDTH_IN, height))
        ax = fig.add_subplot(111, projection="polar" if polar else None)
        (draw_polar if polar else draw_xy)(ax, fig_spec)
        title = fig_spec.get("title", "")
        if polar and fig_spec.get("ylabel"):  # the radius, under the title (no axis to label)
            title = (title + "\n" if title else "") + fig_spec["ylabel"]
        fig.tight_layout(rect=[0, (legend_in + note_in) / height, 1, 1])
        if polar:
            lift_radial_labels(fig, ax)
        # The title goes above, the legend (below) and the note under everything drawn before
        # them, tick labels included (a polar axes' angle labels lie outside its box, where
        # tight_layout does not see them), so that they cover nothing; the tight bounding box
        # then takes in all of it.
        box = figure_box(fig, ax)
        if title:
            fig.suptitle(title, fontsize=7.5, y=box.y1 + 0.01, va="bottom")
        bottom = box.y0
        if below:
            handles, labels = ax.get_legend_handles_labels()
            legend = fig.legend(handles, labels, loc="upper center", ncol=ncol, frameon=False,
                                bbox_to_anchor=(0.5, bottom - 0.01), columnspacing=1.0,
                                handlelength=1.8)
            bottom = figure_box(fig, legend).y0
        elif labelled:
            ax.legend(loc=fig_spec.get("legend", "best"), frameon=False, ncol=ncol)
        if fig_spec.get("note"):
            fig.text(0.01, bottom - 0.01, fig_spec["note"], fontsize=5, color="0.35", va="top")
        path = os.path.join(out_dir, "%s.%s" % (fig_spec["name"], fmt))
        # Tight bounding box: no title, legend or note is clipped at the figure's edge.
        fig.savefig(path, format=fmt, bbox_inches="tight", pad_inches=0.03)
        plt.close(fig)
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
