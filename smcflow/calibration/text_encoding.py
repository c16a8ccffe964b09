"""The text encoding of a record export, decided by where its header names are found.

Rule (one place, used by every text reader):

1. a byte-order mark decides (UTF-8, UTF-16);
2. otherwise the file is decoded, strictly, with each encoding of :data:`TRIAL_ORDER`; an
   encoding *qualifies* when the header's time, displacement and force names are found in the
   name table under it (``header_of`` returns them; the record reader asks first for names and
   known units, then for names alone);
3. if the qualifying encodings read the header differently, the file is refused, naming them;
   if they read it alike but the rest of the text differs (labels, comments), charset-normalizer
   ranks them and the best is taken; if it cannot rank them, the file is refused;
4. if no encoding qualifies, the best decoding (charset-normalizer's rank, else the order) is
   returned with ``header=None`` so that the reader reports the missing header and the encodings
   tried.
"""
from __future__ import annotations

import codecs
from dataclasses import dataclass
from typing import Callable

from smcflow.errors import InputError

__all__ = ["TRIAL_ORDER", "Decoded", "decode", "is_binary"]

#: trial decodings, in order: UTF-8, western and central European Windows code pages,
#: Japanese Shift-JIS (Windows cp932), Chinese GBK, and Latin-1 (which decodes every byte)
TRIAL_ORDER = ("utf-8", "cp1252", "cp1250", "cp932", "gbk", "latin-1")


@dataclass(frozen=True)
class Decoded:
    """Decoded text, the encoding used, the header found under it (or None), encodings tried."""

    text: str
    encoding: str
    header: object
    tried: tuple


def is_binary(raw: bytes) -> bool:
    """Does the file hold NUL bytes (a binary file) without a UTF-16 byte-order mark?"""
    head = raw[:8192]
    return b"\x00" in head and not head.startswith((b"\xff\xfe", b"\xfe\xff"))


def _rank(raw: bytes, encodings: list[str]) -> list[str]:
    """``encodings`` ordered by charset-normalizer's confidence (those it rejects last)."""
    from charset_normalizer import from_bytes

    names = {codecs.lookup(e).name: e for e in encodings}
    results = from_bytes(raw[:200_000], cp_isolation=list(encodings), explain=False)
    order = []
    for m in results:
        e = names.get(codecs.lookup(m.encoding).name)
        if e is not None and e not in order:
            order.append(e)
    return order


def decode(raw: bytes, where: str, header_of: Callable[[str], object]) -> Decoded:
    """Decode an export by the rule of the module docstring.

    Parameters
    ----------
    raw : bytes
        The file's bytes.
    where : str
        The file, for messages.
    header_of : callable
        ``text -> header or None``: the header names found in the text, compared between
        encodings (by ``repr``); a ``line`` attribute, if any, is named in the refusal.

    Raises
    ------
    InputError
        Encodings that read the header differently, or that charset-normalizer cannot rank.
    """
    for bom, enc, name in ((codecs.BOM_UTF8, "utf-8-sig", "utf-8-sig"),
                           (codecs.BOM_UTF16_LE, "utf-16", "utf-16"),
                           (codecs.BOM_UTF16_BE, "utf-16", "utf-16")):
        if raw.startswith(bom):
            try:
                text = raw.decode(enc)
            except UnicodeDecodeError as e:
                raise InputError(f"{where}: byte {e.start}: the file starts with a {name} byte-order "
                                 f"mark but is not valid {name}; re-export it as UTF-8") from None
            return Decoded(text, name, header_of(text), (name,))
    if raw.isascii():
        # every trial decoding gives this text: the first of the order
        text = raw.decode("ascii")
        return Decoded(text, TRIAL_ORDER[0], header_of(text), (TRIAL_ORDER[0],))
    trials, seen = [], {}
    for enc in TRIAL_ORDER:
        try:
            text = raw.decode(enc)
        except UnicodeDecodeError:
            continue
        if text not in seen:
            seen[text] = header_of(text)
        trials.append((enc, text, seen[text]))
    tried = tuple(e for e, _, _ in trials)
    ok = [t for t in trials if t[2] is not None]
    if not ok:
        best = _choose(raw, trials) or trials[0]
        return Decoded(best[1], best[0], None, tried)
    headers = {}
    for enc, text, header in ok:
        headers.setdefault(repr(header), []).append(enc)
    if len(headers) > 1:
        readings = "; ".join(f"{' / '.join(encs)}: {h}" for h, encs in headers.items())
        lines = sorted({getattr(h, "line", None) for _, _, h in ok} - {None})
        at = f" (line {', '.join(map(str, lines))})" if lines else ""
        raise InputError(f"{where}: the header names{at} are found under more than one encoding and read "
                         f"differently ({readings}); re-export the file as UTF-8")
    best = _choose(raw, ok)
    if best is None:
        raise InputError(f"{where}: the header reads alike under {' and '.join(t[0] for t in ok)} but "
                         "the rest of the text does not, and charset-normalizer cannot tell them "
                         "apart; re-export the file as UTF-8")
    return Decoded(best[1], best[0], best[2], tried)


def _choose(raw: bytes, trials: list):
    """The trial whose text charset-normalizer ranks best; decodings giving the same text are one
    reading, represented by its first encoding in :data:`TRIAL_ORDER`. None if it cannot rank."""
    readings = {}
    for t in trials:
        readings.setdefault(t[1], t)
    if len(readings) == 1:
        return trials[0]
    rep = {t[0]: readings[t[1]] for t in trials}
    for enc in _rank(raw, [t[0] for t in trials]):
        return rep[enc]
    return None
