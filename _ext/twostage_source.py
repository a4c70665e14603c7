"""The book's link to its repository: ``{repository}`` (a MyST role).

The intro tells readers where the package and the book's sources live. A public
address of the repository is not part of the project (``twostage_repository_url``
is empty until one exists), so the HTML book carries the repository itself: the
build writes ``twostage-book-source.zip`` beside the pages, every file the
repository tracks (``git ls-files``; outside a git checkout, the source tree
without build products and caches), and ``{repository}`` links it. With
``twostage_repository_url`` set, the role links that address instead and no
archive is written.

The handout edition links nothing and writes no archive: the repository holds
the solutions. The PDF names the archive in plain text.

The archive is the same bytes for the same files: names sorted, one fixed
timestamp, fixed permissions (a rebuild does not change the download).
"""

from __future__ import annotations

import os
import pathlib
import posixpath
import subprocess
import zipfile

from docutils import nodes

ARCHIVE = "twostage-book-source.zip"
#: What the source-tree fallback leaves out: build products, caches, local state.
_SKIP_DIRS = {".git", "_build", "build", "dist", "__pycache__", ".pytest_cache", ".ruff_cache",
              ".hypothesis", ".ipynb_checkpoints", "mutants", ".venv", "venv",
              "node_modules"}
_SKIP_PREFIXES = (".jupyter_cache",)
_SKIP_SUFFIXES = (".egg-info", ".pyc")
_DATE = (2026, 1, 1, 0, 0, 0)        # one fixed timestamp for every member (reproducible)


def source_files(root):
    """Sorted repository-relative paths of the files the archive holds."""
    root = pathlib.Path(root)
    try:
        out = subprocess.run(["git", "ls-files", "-z"], cwd=root, check=True,
                             capture_output=True).stdout
        files = [f for f in out.decode("utf-8").split("\0") if f]
    except (OSError, subprocess.CalledProcessError):
        files = []
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames[:] = sorted(d for d in dirnames if d not in _SKIP_DIRS
                                 and not d.startswith(_SKIP_PREFIXES)
                                 and not d.endswith(_SKIP_SUFFIXES))
            rel = pathlib.Path(dirpath).relative_to(root)
            files += [(rel / f).as_posix() for f in filenames
                      if not f.endswith(_SKIP_SUFFIXES)]
    # a tracked file deleted in the work tree is not in the archive
    return sorted(f for f in files if (root / f).is_file())


def write_archive(root, target):
    """Write the zip of :func:`source_files` under the folder ``twostage-book/``."""
    root, target = pathlib.Path(root), pathlib.Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(target, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for rel in source_files(root):
            info = zipfile.ZipInfo(f"twostage-book/{rel}", date_time=_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            executable = os.access(root / rel, os.X_OK)
            info.external_attr = (0o100755 if executable else 0o100644) << 16
            zf.writestr(info, (root / rel).read_bytes())
    return target


def _archive_wanted(config):
    return config.twostage_edition != "handout" and not config.twostage_repository_url


def repository_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    """``{repository}`text``` : a link to the repository (see the module docstring)."""
    env = inliner.document.settings.env
    config = env.config
    label = text or "the repository"
    if config.twostage_repository_url:
        return [nodes.reference(rawtext, label, refuri=config.twostage_repository_url)], []
    if config.twostage_edition == "handout":
        note = " (not linked in the handout edition: the repository holds the solutions)"
        return [nodes.Text(label + note)], []
    return [_ArchiveLink(rawtext, label)], []


class _ArchiveLink(nodes.reference):
    """Resolved per builder in :func:`_resolve`: a relative link in HTML, text in LaTeX."""


def _resolve(app, doctree, docname):
    for node in list(doctree.findall(_ArchiveLink)):
        label = node.astext()
        if app.builder.format == "html":
            depth = posixpath.dirname(app.builder.get_target_uri(docname))
            uri = posixpath.relpath(ARCHIVE, depth or ".")
            link = nodes.reference(node.rawsource, "", refuri=uri)
            link += nodes.Text(label)
            new = nodes.inline()
            new += link
            new += nodes.Text(f" ({ARCHIVE}, a zip of its files: unzip it and work in its "
                              "folder twostage-book/)")
        else:
            new = nodes.Text(f"{label} (its files are the archive {ARCHIVE}, "
                             "downloadable from the HTML book)")
        node.replace_self(new)


def _write(app, exception):
    if exception is not None or app.builder.format != "html" or not _archive_wanted(app.config):
        return
    write_archive(app.srcdir, pathlib.Path(app.outdir) / ARCHIVE)


def setup_source(app):
    """Register the role, its config value and the archive writer (from twostage_book)."""
    app.add_config_value("twostage_repository_url", "", "env", [str])
    app.add_role("repository", repository_role)
    app.connect("doctree-resolved", _resolve)
    app.connect("build-finished", _write)
