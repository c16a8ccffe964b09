"""Child processes that die with smcflow, started without losing a Ctrl-C.

On Linux every child smcflow starts gets ``prctl(PR_SET_PDEATHSIG)``: when smcflow dies, whatever
the signal (SIGTERM, SIGKILL, a crash), the child gets ``sig``, so no solver or compiler is left
running and writing. On other systems (macOS, BSD) there is no such call; the callers still stop
their children on an error or a Ctrl-C.
"""
from __future__ import annotations

import os
import signal
import subprocess
from typing import Sequence

__all__ = ["die_with_parent", "start_child"]

_PR_SET_PDEATHSIG = 1
_LIBC = None


def _libc():
    global _LIBC
    if _LIBC is None:
        import ctypes
        import ctypes.util
        try:
            _LIBC = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        except OSError:
            _LIBC = False
    return _LIBC


def die_with_parent(sig: int = signal.SIGKILL, mask=None):
    """A ``preexec_fn`` for :class:`subprocess.Popen`: the child gets ``sig`` when its parent dies
    (Linux ``prctl(PR_SET_PDEATHSIG)``), or None where the system has no such call.

    The parent's pid is taken now, so a parent that died between ``fork`` and ``prctl`` is noticed
    (the child then exits at once instead of running unattended). ``mask``: the signal mask the
    child restores before ``exec`` (see :func:`start_child`).
    """
    import sys
    if not sys.platform.startswith("linux"):
        return None
    libc = _libc()
    if not libc:
        return None
    parent = os.getpid()

    def preexec():
        if mask is not None:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        libc.prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0)
        if os.getppid() != parent:
            os._exit(1)
    return preexec


def start_child(cmd: Sequence[str], sig: int = signal.SIGKILL, **kw) -> subprocess.Popen:
    """Start a child that dies with smcflow (:func:`die_with_parent`), without losing a Ctrl-C.

    Python runs its at-fork hooks when a ``preexec_fn`` is given, and a KeyboardInterrupt raised in
    one of them is printed and dropped. SIGINT is therefore blocked while the child is forked (the
    child restores the mask before ``exec``) and delivered when ``Popen`` has returned: then the
    child exists and is stopped (its process group with ``start_new_session=True``) before the
    KeyboardInterrupt goes on. ``kw``: :class:`subprocess.Popen`'s.
    """
    if die_with_parent(sig) is None or not hasattr(signal, "pthread_sigmask"):
        return subprocess.Popen(list(cmd), **kw)
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        proc = subprocess.Popen(list(cmd), preexec_fn=die_with_parent(sig, old), **kw)
    except BaseException:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
        raise
    try:
        pending = signal.SIGINT in signal.sigpending()
        signal.pthread_sigmask(signal.SIG_SETMASK, old)   # a pending Ctrl-C is raised here
        if pending:
            raise KeyboardInterrupt
    except KeyboardInterrupt:
        if kw.get("start_new_session"):
            os.killpg(proc.pid, signal.SIGTERM)
        else:
            proc.kill()
        proc.wait()
        raise
    return proc
