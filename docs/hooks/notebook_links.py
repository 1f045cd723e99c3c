"""MkDocs hook: links in the notebooks that point into ``docs/`` lead to the site's pages.

A notebook's first cell cites its method notes as ``../docs/methods/<note>.md``, a path that works
where the notebook is read in the repository (Jupyter, a code host). In the site the notebooks
sit at ``notebooks/`` beside the pages of ``docs/``, so ``on_page_content`` rewrites such a link
to ``../methods/<note>.html`` (``../../methods/<note>/`` with directory URLs).
"""

from __future__ import annotations

import re


_REPO_DOCS_LINK = re.compile(r'href="\.\./docs/(?P<page>[^"#]+?)\.md(?P<anchor>#[^"]*)?"')


def on_page_content(html, page, config, files):
    """Rewrite the repository links of a notebook page (see the module docstring)."""
    if page.file.src_uri.startswith("notebooks/"):
        up, suffix = ("../../", "/") if config.use_directory_urls else ("../", ".html")
        html = _REPO_DOCS_LINK.sub(lambda m: f'href="{up}{m["page"]}{suffix}{m["anchor"] or ""}"', html)
    return html
