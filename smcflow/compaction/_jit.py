"""How the compaction kernels are compiled: numba, cached on disk, one machine code per types.

Two decorators replace ``numba.njit(cache=True)`` in this package:

* :func:`kernel`: a function called from Python (and possibly from compiled code);
* :func:`inner`: a function called only from compiled code. It has no Python entry point: numba
  otherwise writes, for every compiled function, a CPython wrapper and a C wrapper that unbox and
  check each array of its arguments; with state tuples of up to 28 arrays those wrappers were 40 %
  of the compile of the network's border operations (``smcflow bootstrap`` on an empty cache),
  for code that never runs. Calling an ``inner`` function from Python raises ``TypeError``
  (make it a ``kernel``).

Both compile a function once per argument *types*. By default numba compiles a function called
from compiled code with a constant argument (``f(x, 1)``, ``g(True)``, a counter still at its
initial 0 during type inference) once for that literal value and again for its type: the border
operations were compiled five times over. Here the arguments' literal types are widened to their
types before numba looks up or compiles the callee (the literal value is never used to type these
kernels), which changes no result.

How the machine code is made. numba keeps each compiled function's code in a library, which it
finalises at once: it links in the libraries of the functions called, optimises the whole module
(LLVM, ``-O3``) and translates it to machine code. A chain of calls eight levels deep was thus
optimised and translated at every level, and each function with its own Python entry point. Here:

* an :func:`inner` function's library is only linked when finalised (:class:`_LinkOnlyLibrary`):
  each of its functions has had numba's function passes, and its callers optimise and translate
  the linked module; it has no machine code of its own, so it is not cached on disk (its callers
  are, with its code in theirs);
* a :func:`kernel` called from compiled code is compiled there as an :func:`inner` function (its
  twin, :attr:`_Dispatcher._twin`), not with its Python entry point;
* in a :func:`kernel`'s module, the functions linked in are made internal before the module is
  optimised (:class:`_KernelLibrary`), so that LLVM drops what they do not use of their arguments
  (the state tuples pass every array as separate fields) and the functions it inlines everywhere.

The cache on disk. numba stamps a cached function with its own source file (time, size), and a
kernel's machine code holds the code of the :func:`inner` functions it calls from the package's
other files: an edit of ``_policy.py`` alone left ``_network_path.run`` loaded from the cache with
the old policy in it. Here every kernel is stamped with a digest of all this package's sources
(:data:`SOURCES_STAMP`), so that an edit of any of them recompiles every kernel.

None of this changes a floating-point operation (LLVM does not reassociate without fast-math): the
paths are bitwise the same. On this 2-core machine (shared, load ~2.8) the 600-bundle shear
``smcflow compact`` on an empty cache took 30 s of CPU instead of 40 s:
benchmarks/results/compaction_compile.md.
"""
from __future__ import annotations

import hashlib
from pathlib import Path

from numba.core import compiler, config, types
from numba.core.codegen import JITCodeLibrary
from numba.core.environment import lookup_environment
from numba.core.registry import CPUDispatcher

__all__ = ["kernel", "inner"]


def _unliteral(t):
    """The type ``t`` without literal values (also inside plain tuples)."""
    if isinstance(t, (types.Tuple, types.UniTuple)):
        return types.BaseTuple.from_types([_unliteral(x) for x in t.types])
    return types.unliteral(t)


class _Dispatcher(CPUDispatcher):
    """numba's CPU dispatcher, compiling for the widened types of a call from compiled code."""

    #: the same function as an :func:`inner` one, which calls from compiled code compile (None: this one)
    _twin = None
    #: a compile of this kernel under way in another process (:func:`smcflow.compaction.warm.compiled_aside`):
    #: a function that waits for it (its machine code is then in numba's cache, which the compile loads)
    aside = None

    @property
    def _numba_type_(self):
        # the type numba gives this function where compiled code refers to it
        return super()._numba_type_ if self._twin is None else self._twin._numba_type_

    def compile(self, sig):
        if self.aside is not None:
            wait, self.aside = self.aside, None
            wait()
        return super().compile(sig)

    def add_overload(self, cres):
        super().add_overload(cres)
        _bind_environments(cres.library)

    def get_call_template(self, args, kws):
        return super().get_call_template(tuple(_unliteral(a) for a in args),
                                         {k: _unliteral(v) for k, v in kws.items()})


class _InnerDispatcher(_Dispatcher):
    """A dispatcher without Python entry point (its calls from compiled code only)."""

    def __call__(self, *args, **kws):
        raise TypeError(f"{self.py_func.__module__}.{self.py_func.__name__} is compiled for calls from "
                        f"compiled code only (smcflow.compaction._jit.inner); decorate it with "
                        f"smcflow.compaction._jit.kernel to call it from Python")

    def add_overload(self, cres):
        CPUDispatcher.add_overload(self, cres)    # no machine code: its callers bind its environment


class _LinkOnlyLibrary(JITCodeLibrary):
    """The code of an :func:`inner` function: LLVM IR after numba's function passes, for its callers
    to link, optimise and translate (no module optimisation, no machine code here)."""

    @property
    def codegen(self):
        return _UnboundCodegen(self._codegen)

    def _optimize_final_module(self):
        pass

    def _finalize_final_module(self):
        self._finalize_dynamic_globals()
        self._verify_declare_only_symbols()
        self._finalized = True


class _KernelLibrary(JITCodeLibrary):
    """The code of a :func:`kernel`: the functions linked in are internal to its module."""

    _own = frozenset()

    def finalize(self):
        self._own = frozenset(f.name for f in self._final_module.functions if not f.is_declaration)
        super().finalize()

    def _optimize_final_module(self):
        for f in self._final_module.functions:
            if not f.is_declaration and f.name not in self._own:
                f.linkage = "internal"
        super()._optimize_final_module()


class _UnboundCodegen:
    """numba's code generator, except that it binds no environment (:func:`_bind_environments` does)."""

    def __init__(self, codegen):
        self._codegen = codegen

    def __getattr__(self, name):
        return getattr(self._codegen, name)

    def set_env(self, env_name, env):
        pass


def _bind_environments(library):
    """Point each numba environment that the machine code of ``library`` refers to at its object.

    numba binds a compiled function's environment (the Python objects of its error paths) when it
    makes its machine code; an :func:`inner` function has none, and its environment is bound in its
    callers' machine code, as numba does for the functions of a library loaded from the cache.
    """
    engine = library.codegen._engine
    for gv in library._final_module.global_variables:
        if gv.name.startswith("_ZN08NumbaEnv") and engine.get_global_value_address(gv.name):
            env = lookup_environment(gv.name)
            if env is not None:
                library.codegen.set_env(gv.name, env)


def _compiler(name, library_class, cache):
    """numba's compiler (class ``name``), writing the function's code to a ``library_class`` library."""

    class Compiler(compiler.Compiler):
        def compile_extra(self, func):
            if self.state.library is None:
                self.state.library = library_class(self.state.targetctx.codegen(), func.__qualname__)
                if cache:
                    self.state.library.enable_object_caching()
            return super().compile_extra(func)

    Compiler.__name__ = Compiler.__qualname__ = name
    return Compiler


_InnerCompiler = _compiler("_InnerCompiler", _LinkOnlyLibrary, cache=False)
_KernelCompiler = _compiler("_KernelCompiler", _KernelLibrary, cache=True)


def sources_stamp(folder):
    """A digest of the Python sources in ``folder`` (names and contents)."""
    digest = hashlib.sha256()
    for path in sorted(Path(folder).glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


#: the stamp of every kernel's cache entries: this package's sources (see the module's doc)
SOURCES_STAMP = ("smcflow.compaction", sources_stamp(Path(__file__).parent))


def _jit(fn, cls, options, pipeline, cache):
    if config.DISABLE_JIT:
        return fn
    disp = cls(py_func=fn, locals={}, targetoptions=dict(nopython=True, **options), pipeline_class=pipeline)
    if cache:
        disp.enable_caching()
        index = disp._cache._cache_file
        index._source_stamp = SOURCES_STAMP   # numba's: the function's own file
        index._load_index = _tolerant(index._load_index)
    return disp


def _tolerant(load_index):
    """numba's load of a cache index, reading an index that names a type these sources no longer
    define (the cache of an older smcflow) as an empty one, as numba reads a stale stamp: numba
    unpickles the index before it compares the stamp, and a class since removed raised there."""
    def load():
        try:
            return load_index()
        except (AttributeError, ImportError):
            return {}
    return load


def kernel(fn):
    """``numba.njit(cache=True)``, one compile per argument types (see the module's doc)."""
    disp = _jit(fn, _Dispatcher, {}, _KernelCompiler, cache=True)
    if disp is not fn:
        disp._twin = inner(fn)
    return disp


def inner(fn=None, *, inline=False):
    """:func:`kernel` without a Python entry point: for functions called from compiled code only.

    ``inline=True`` (``@inner(inline=True)``): numba inlines the function's code into its caller
    (its single call site) instead of compiling it on its own, which saves the passing of the
    state tuples' arrays, field by field, at the call.
    """
    options = dict(no_cpython_wrapper=True, no_cfunc_wrapper=True, inline="always" if inline else "never")

    def jit(f):
        return _jit(f, _InnerDispatcher, options, _InnerCompiler, cache=False)
    return jit if fn is None else jit(fn)
