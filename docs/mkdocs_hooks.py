"""MkDocs hooks (``hooks:`` in mkdocs.yml).

``docs/conventions.md`` is added to the Reference section of the nav when, and only when, the file
exists, so the page can be written later without touching mkdocs.yml and the build never names a page
that is not there.
"""

from __future__ import annotations

from pathlib import Path

OPTIONAL_PAGES = {"Conventions": "conventions.md"}


def on_config(config, **kwargs):
    docs = Path(config["docs_dir"])
    nav = config.get("nav") or []
    reference = next(
        (entry["Reference"] for entry in nav if isinstance(entry, dict) and "Reference" in entry), None
    )
    if reference is None:
        return config
    listed = {page for entry in reference if isinstance(entry, dict) for page in entry.values()}
    for title, page in OPTIONAL_PAGES.items():
        if (docs / page).is_file() and page not in listed:
            reference.append({title: page})
    return config
