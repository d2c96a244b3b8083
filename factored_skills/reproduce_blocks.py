"""The ``<!-- reproduce:NAME -->`` blocks of the documentation: reading them, comparing a report's with
them, and pasting a report's into the pages (``reproduce --readme``, ``--paste-into``).

Every page is checked before any run starts (a regular file, UTF-8, every block closed, bounded size and
count), and a page the paste does not change is left byte for byte as it was.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Sequence
from pathlib import Path

from factoring.sweep.atomic import atomic_write


def _opened(line: str) -> str | None:
    """The block name if ``line`` opens a reproduce block (``<!-- reproduce:NAME -->``), else None."""
    line = line.rstrip("\r")
    if line.startswith("<!-- reproduce:") and line.endswith("-->"):
        return line[len("<!-- reproduce:") : -len("-->")].strip()
    return None


def _closes(line: str, name: str) -> bool:
    return line.startswith(f"<!-- /reproduce:{name}")


def _blocks(text: str) -> dict[str, list[str]]:
    found: dict[str, list[str]] = {}
    current: str | None = None
    for line in text.splitlines():
        if (name := _opened(line)) is not None:
            current = name
            found[current] = []
        elif current is not None and _closes(line, current):
            current = None
        elif current is not None:
            found[current].append(line)
    return found


def unclosed_block(target: str) -> str | None:
    """The first reproduce block of ``target`` that is opened and never closed, or None."""
    current: str | None = None
    for line in target.split("\n"):
        if current is None:
            current = _opened(line)
        elif _closes(line, current):
            current = None
    return current


def paste_blocks(report: str, target: str) -> tuple[str, list[str]]:
    """``target`` with each of its reproduce blocks replaced by the report's block of the same name.

    Figure lines are left out (the pages show their own figures). Returns the new text and the names pasted;
    blocks the report does not have are kept as they are. Only ``\n`` separates lines: every other byte
    of ``target`` (CRLF endings, form feeds, U+2028) outside the pasted blocks is kept as it was, and a
    CRLF file gets CRLF lines pasted, so a target with nothing to change comes back identical.
    """
    ours = _blocks(report)
    end = "\r" if "\r\n" in target else ""
    out: list[str] = []
    pasted: list[str] = []
    skipping: str | None = None
    for line in target.split("\n"):
        if skipping is not None:
            if _closes(line, skipping):
                out += [kept + end for kept in ours[skipping] if not kept.startswith("![")]
                out.append(line)
                skipping = None
            continue
        out.append(line)
        name = _opened(line)
        if name is not None and name in ours:
            skipping = name
            pasted.append(name)
    if skipping is not None:
        raise ValueError(f"--paste-into: block {skipping!r} has no closing '<!-- /reproduce:{skipping} -->'")
    return "\n".join(out), pasted


PASTE_LIMIT = 16 * 2**20
"""The largest file ``--paste-into`` (or ``--readme``) reads (a documentation page is a few hundred kB)."""

MAX_PAGES = 1000
"""The most ``*.md`` files one folder given to ``--paste-into`` or ``--readme`` may hold."""


def _has_blocks(text: str) -> bool:
    return any(_opened(line) is not None for line in text.split("\n"))


def paste_target(name: str | Path, flag: str = "--paste-into") -> tuple[Path, str]:
    """One Markdown file and its text, checked before any run starts: a regular file (not a link),
    UTF-8, every reproduce block closed."""
    target = Path(name)
    if target.is_symlink() or not target.is_file():
        raise ValueError(f"{flag} {target}: not a regular file")
    try:
        with open(target, "rb") as handle:
            data = handle.read(PASTE_LIMIT + 1)
    except OSError as exc:
        raise ValueError(f"{flag} {target}: cannot read it ({exc.strerror or exc})") from None
    if len(data) > PASTE_LIMIT:
        raise ValueError(f"{flag} {target}: larger than {PASTE_LIMIT // 2**20} MB")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"{flag} {target}: not UTF-8 text (byte {exc.start})") from None
    name_open = unclosed_block(text)
    if name_open is not None:
        raise ValueError(
            f"{flag}: block {name_open!r} of {target} has no closing '<!-- /reproduce:{name_open} -->'"
        )
    return target, text


def markdown_pages(folder: Path, flag: str = "--paste-into") -> list[Path]:
    """Every ``*.md`` file under ``folder``, in path order, without following a link: a linked
    subfolder is not entered and a linked ``*.md`` file is refused (as a linked file argument is)."""
    pages: list[Path] = []
    for top, folders, files in os.walk(folder, followlinks=False):
        folders.sort()
        for name in sorted(files):
            if name.endswith(".md"):
                pages.append(Path(top) / name)
                if len(pages) > MAX_PAGES:
                    raise ValueError(f"{flag} {folder}: holds more than {MAX_PAGES} .md files")
    return pages


def paste_targets(names: Sequence[str | Path], flag: str = "--paste-into") -> list[tuple[Path, str]]:
    """Every Markdown file named, or found in a folder named, with its text: each checked as
    :func:`paste_target` checks a file, all before any run starts. A folder contributes only its pages
    that hold reproduce blocks; a file named on its own is taken whatever it holds."""
    found: list[tuple[Path, str]] = []
    seen: set[Path] = set()
    for name in names:
        path = Path(name)
        if path.is_dir() and not path.is_symlink():
            pages = [paste_target(page, flag) for page in markdown_pages(path, flag)]
            pages = [(page, text) for page, text in pages if _has_blocks(text)]
        else:
            pages = [paste_target(path, flag)]
        for page, text in pages:
            if page.resolve() not in seen:
                seen.add(page.resolve())
                found.append((page, text))
    return found


def write_pasted(target: Path, old: str, new: str) -> bool:
    """Write ``new`` over ``target`` keeping its mode; nothing at all if it equals ``old`` (the file, its
    mode and its hard links stay as they were). Whether it wrote."""
    if new == old:
        return False
    mode = stat.S_IMODE(os.stat(target).st_mode)

    def write(tmp: str) -> None:
        Path(tmp).write_bytes(new.encode("utf-8"))
        os.chmod(tmp, mode)

    atomic_write(target, write, target.suffix or ".md")
    return True


def unreproduced(readme: str, report: str, ran: Sequence[str] | None = None) -> list[str]:
    """Lines of a documented page's reproduce blocks that the report's blocks do not contain.

    With ``ran`` (the names of the blocks this run made), only those blocks are checked: a run of some
    experiments (``--only``) says nothing about the others' lines."""
    ours = _blocks(report)
    missing = []
    for name, lines in _blocks(readme).items():
        if ran is not None and name not in ran:
            continue
        have = set(ours.get(name, []))
        missing += [
            f"{name}: {line}"
            for line in lines
            if line.strip() and not line.startswith("*") and line not in have
        ]
    return missing
