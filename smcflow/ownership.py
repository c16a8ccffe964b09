"""Which files smcflow wrote: the one place of the marks that let it replace its own outputs.

smcflow never overwrites a file it did not write. A file it writes carries a mark in its content,
so that a later run can tell its own output from the user's file of the same name:

* a TOML file (material card, scene) starts with :data:`CARD_MARK` or :data:`SCENE_MARK`;
* a JSON document holds ``"written_by": "smcflow …"`` (:data:`JSON_MARK`);
* a PNG figure holds the text chunk ``Software = smcflow …`` (:func:`save_figure`);
* a VTK file (``.vtu``, ``.vtp``: XML; ``.vtk``: legacy) holds ``written by smcflow …``: an XML
  comment after the declaration, the title line of a legacy file (:func:`write_marked_vtk`);
* a CSV table starts with its own header line (the caller passes it as ``header``).

Folders of results and OpenFOAM cases carry their own mark files (``smcflow.foam.case``).
"""
from __future__ import annotations

import json
import os
import stat
import struct
import tempfile
from pathlib import Path

from smcflow.errors import InputError

__all__ = ["CARD_MARK", "SCENE_MARK", "JSON_MARK", "SOFTWARE", "VTK_MARK", "written_by_smcflow", "missing_mark",
           "refuse_foreign", "save_figure", "write_marked_vtk"]

#: The first line of every material card smcflow writes.
CARD_MARK = "# smcflow material card"
#: The first line of every scene smcflow writes.
SCENE_MARK = "# smcflow scene"
#: The key of every JSON document smcflow writes, and its value's prefix.
JSON_MARK = ("written_by", "smcflow")
#: The ``Software`` text of every figure smcflow writes.
SOFTWARE = "smcflow"
#: The words of every VTK file smcflow writes (an XML comment, or a legacy file's title line).
VTK_MARK = "written by smcflow"

_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _png_software(path: Path) -> str:
    """The ``Software`` tEXt chunk of a PNG file ('' if none, or not a PNG)."""
    with open(path, "rb") as f:
        if f.read(8) != _PNG_SIGNATURE:
            return ""
        while True:
            head = f.read(8)
            if len(head) < 8:
                return ""
            n, kind = struct.unpack(">I4s", head)
            if kind == b"IDAT" or kind == b"IEND":       # text chunks of interest come first
                return ""
            data = f.read(n)
            f.read(4)                                     # CRC
            if kind == b"tEXt" and b"\0" in data:
                key, _, value = data.partition(b"\0")
                if key == b"Software":
                    return value.decode("latin-1")


def _toml_marked(p: Path) -> bool:
    """Whether the TOML file ``p`` starts with the card or the scene mark."""
    with open(p, encoding="utf-8") as f:
        return f.readline().startswith((CARD_MARK, SCENE_MARK))


def _json_marked(p: Path) -> bool:
    """Whether the JSON file ``p`` is an object holding :data:`JSON_MARK`."""
    doc = json.loads(p.read_text(encoding="utf-8"))
    return isinstance(doc, dict) and str(doc.get(JSON_MARK[0], "")).startswith(JSON_MARK[1])


def _png_marked(p: Path) -> bool:
    """Whether the PNG file ``p`` has smcflow's ``Software`` text."""
    return _png_software(p).startswith(SOFTWARE)


def _vtk_marked(p: Path) -> bool:
    """Whether the VTK file ``p`` carries :data:`VTK_MARK` in its first lines (the comment after the
    XML declaration, or the title, the second line, of a legacy file)."""
    with open(p, "rb") as f:
        head = f.read(4096).split(b"\n")[:3]
    mark = VTK_MARK.encode()
    return any(line.startswith(b"<!--" + mark) or line.startswith(mark) for line in head[1:3])


#: The files whose content tells whether smcflow wrote them, by suffix: the test of the mark, and
#: what a file without it lacks (the words of a refusal, :func:`missing_mark`).
_MARKS = {
    ".toml": (_toml_marked, f"its first line is neither {CARD_MARK!r} nor {SCENE_MARK!r}"),
    ".json": (_json_marked, f"it has no \"{JSON_MARK[0]}\": \"{JSON_MARK[1]} ...\" key"),
    ".png": (_png_marked, "its Software text is not smcflow's"),
    ".vtu": (_vtk_marked, f"it has no {VTK_MARK!r} comment after its first line"),
    ".vtp": (_vtk_marked, f"it has no {VTK_MARK!r} comment after its first line"),
    ".vtk": (_vtk_marked, f"its title line is not {VTK_MARK!r} ..."),
}


def written_by_smcflow(path: str | Path, header: str | None = None, suffix: str | None = None) -> bool:
    """Whether the existing file ``path`` is one smcflow wrote and may replace (see the module
    docstring; ``header``: the first line of a table smcflow writes; ``suffix``: the kind of file
    smcflow writes there, when the name has another, e.g. a JSON summary named ``out.txt``). Any
    other file is the user's."""
    p = Path(path)
    try:
        if header is not None:
            with open(p, encoding="utf-8") as f:
                return f.readline().rstrip("\r\n") == header
        marked = _MARKS.get((suffix or p.suffix).lower())
        return marked is not None and marked[0](p)
    except (OSError, ValueError):
        return False


def missing_mark(path: str | Path) -> str | None:
    """The mark the existing file ``path`` lacks, in words ("its first line is neither ..."), when
    its suffix is one smcflow marks (see the module docstring) and smcflow did not write it;
    None when it carries the mark, or when its suffix carries none (the caller decides for those)."""
    marked = _MARKS.get(Path(path).suffix.lower())
    if marked is None or written_by_smcflow(path):
        return None
    return marked[1]


def refuse_foreign(path: str | Path, what: str = "", header: str | None = None,
                   fix: str = "give another --out folder") -> None:
    """Raise unless ``path`` is absent or a file smcflow wrote (:func:`written_by_smcflow`);
    ``what`` names the command that writes it, for the message (e.g. ``"calibrate --check"``),
    and ``fix`` the way out besides moving it (a command's folder option, a file name).

    Raises
    ------
    InputError
        ``path`` is a folder, or a file smcflow did not write; the message names it, the mark it
        lacks (:func:`missing_mark`) and the way out.
    """
    p = Path(path)
    by = f" ({what} writes this file)" if what else ""
    if p.is_dir():
        raise InputError(f"{p}: is a folder{by}; move it, or {fix}")
    if p.exists() and not written_by_smcflow(p, header):
        lacks = f"its first line is not {header!r}" if header is not None else missing_mark(p)
        why = f" ({lacks})" if lacks else ""
        raise InputError(f"{p}: exists and was not written by smcflow{by}{why}; smcflow never overwrites it: "
                         f"move it, or {fix}")


def save_figure(fig, path: str | Path, **kwargs) -> Path:
    """``fig.savefig`` with smcflow's mark in a PNG (its ``Software`` text), refusing to replace a
    PNG that smcflow did not write (:func:`refuse_foreign`). Other formats (PDF, SVG) carry no mark
    that is read back: the command's own output check decides for them."""
    from smcflow import __version__

    p = Path(path)
    if p.suffix.lower() == ".png":
        refuse_foreign(p)
        kwargs.setdefault("metadata", {"Software": f"{SOFTWARE} {__version__}"})
    fig.savefig(p, **kwargs)
    return p


def write_marked_vtk(path: str | Path, write) -> Path:
    """Write a VTK file with smcflow's mark. ``write(tmp)`` writes the file (meshio, pyvista) to a
    temporary name beside ``path`` that keeps its suffix (the writers choose the format by it); the
    mark goes in (:data:`VTK_MARK`: an XML comment after the declaration line of a ``.vtu`` or
    ``.vtp``, the title line of a legacy ``.vtk``) and the result replaces ``path`` in one rename,
    keeping the permissions of the file it replaces (through a symbolic link: the file linked to).
    Refuses to replace a file that smcflow did not write (:func:`refuse_foreign`); the parent folders
    are created.

    Raises
    ------
    InputError
        ``path`` is a folder, or a file smcflow did not write.
    """
    from smcflow import __version__

    p = Path(path)
    target = Path(os.path.realpath(p)) if p.is_symlink() else p     # a link: its file is replaced, not the link
    refuse_foreign(target, fix="give another file name")      # every suffix of a VTK file is marked
    target.parent.mkdir(parents=True, exist_ok=True)
    made = []                 # the temporary files, each a fresh name: only these are removed
    try:
        for _ in range(2):
            fd, name = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix, dir=target.parent)
            os.close(fd)
            made.append(Path(name))
        raw, marked = made
        write(raw)
        with open(raw, "rb") as src, open(marked, "wb") as dst:
            dst.write(src.readline())
            if p.suffix.lower() == ".vtk":          # legacy: the version line, then the title (< 256 characters)
                title = src.readline().rstrip(b"\r\n").decode("latin-1")
                dst.write(f"{VTK_MARK} {__version__} ({title})"[:255].encode("latin-1") + b"\n")
            else:
                dst.write(f"<!--{VTK_MARK} {__version__}-->\n".encode())
            while chunk := src.read(1 << 20):
                dst.write(chunk)
        if target.exists():                  # the permissions of the file replaced, else of a new file
            mode = stat.S_IMODE(target.stat().st_mode)
        else:
            mode = os.umask(0)
            os.umask(mode)
            mode = 0o666 & ~mode             # (mkstemp's are 0600)
        os.chmod(marked, mode)
        os.replace(marked, target)
    finally:
        for tmp in made:
            tmp.unlink(missing_ok=True)
    return p
