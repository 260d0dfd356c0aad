"""sphinx-gallery image scraper for the figures hemkit.plot returns.

hemkit.plot builds its figures with ``matplotlib.figure.Figure`` (never pyplot), so
sphinx-gallery's own matplotlib scraper, which asks pyplot for its open figures, does not see
them. This scraper saves every new ``Figure`` bound to a name in the example's namespace
after each code block, once per figure; it runs before the matplotlib scraper and skips
the figures pyplot manages (that scraper saves and closes those).
"""

from __future__ import annotations

from matplotlib.figure import Figure


def scrape_figures(block, block_vars, gallery_conf, **kwargs):
    """Save the example's not-yet-saved :class:`~matplotlib.figure.Figure` objects as images."""
    from sphinx_gallery.scrapers import figure_rst

    seen = block_vars.setdefault("hemkit_saved_figures", set())
    paths = []
    for obj in list(block_vars["example_globals"].values()):
        if isinstance(obj, Figure) and id(obj) not in seen and obj.canvas.manager is None:
            seen.add(id(obj))
            path = next(block_vars["image_path_iterator"])
            obj.savefig(path, dpi=90)
            paths.append(path)
    return figure_rst(paths, gallery_conf["src_dir"])
