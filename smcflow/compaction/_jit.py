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
"""
from __future__ import annotations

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

    def add_overload(self, cres):
        super().add_overload(cres)
        _bind_environments(cres.library)

    def get_call_template(self, args, kws):
        return super().get_call_template(tuple(_unliteral(a) for a in args),
                                         {k: _unliteral(v) for k, v in kws.items()})


class _LinkOnlyLibrary(JITCodeLibrary):
    """The code of an :func:`inner` function, kept as optimised LLVM IR for linking into its callers.

    numba finalises every compiled function's library: it links in the libraries of the
    functions it calls, optimises the whole module again and translates it to machine code. The
    machine code of a function without Python entry point is never run (its callers link its IR
    and translate it with theirs), and its callers optimise the linked module themselves; so here
    finalising only links (each function's own passes have run when its IR was added).
    """

    @property
    def codegen(self):
        return _UnboundCodegen(self._codegen)

    def _optimize_final_module(self):
        pass

    def _finalize_final_module(self):
        self._finalize_dynamic_globals()
        self._verify_declare_only_symbols()
        self._finalized = True


class _UnboundCodegen:
    """numba's code generator, except that an environment is not bound (see :func:`_bind_environments`)."""

    def __init__(self, codegen):
        self._codegen = codegen

    def __getattr__(self, name):
        return getattr(self._codegen, name)

    def set_env(self, env_name, env):
        pass


def _bind_environments(library):
    """Point each numba environment the machine code of ``library`` refers to at its object.

    numba binds a compiled function's environment (the Python objects its error paths use) when
    its machine code is made; an :func:`inner` function has none of its own, and its environment
    is bound in each caller's machine code, as numba does for the functions of a cached library.
    """
    engine = library.codegen._engine
    for gv in library._final_module.global_variables:
        if gv.name.startswith("_ZN08NumbaEnv") and engine.get_global_value_address(gv.name):
            env = lookup_environment(gv.name)
            if env is not None:
                library.codegen.set_env(gv.name, env)


class _InnerCompiler(compiler.Compiler):
    """numba's compiler, writing the function's code to a :class:`_LinkOnlyLibrary`."""

    def compile_extra(self, func):
        if self.state.library is None:
            self.state.library = _LinkOnlyLibrary(self.state.targetctx.codegen(), func.__qualname__)
        return super().compile_extra(func)


class _InnerDispatcher(_Dispatcher):
    """A dispatcher without Python entry point (its calls from compiled code only)."""

    def add_overload(self, cres):
        CPUDispatcher.add_overload(self, cres)     # no machine code: its environment is bound by its callers

    def __call__(self, *args, **kws):
        raise TypeError(f"{self.py_func.__module__}.{self.py_func.__name__} is compiled for calls from "
                        f"compiled code only (smcflow.compaction._jit.inner); decorate it with "
                        f"smcflow.compaction._jit.kernel to call it from Python")


def _jit(fn, cls, options, pipeline=compiler.Compiler, cache=True):
    if config.DISABLE_JIT:
        return fn
    disp = cls(py_func=fn, locals={}, targetoptions=dict(nopython=True, **options), pipeline_class=pipeline)
    if cache:
        disp.enable_caching()
    return disp


def kernel(fn):
    """``numba.njit(cache=True)``, one compile per argument types (see the module's doc)."""
    return _jit(fn, _Dispatcher, {})


def inner(fn=None, *, inline=False):
    """:func:`kernel` without a Python entry point: for functions called from compiled code only.

    ``inline=True`` (``@inner(inline=True)``): numba inlines the function's code into its caller
    (its single call site) instead of compiling it on its own. Each compiled function is linked
    with, optimised with and translated to machine code with every function it calls, so a chain
    of calls eight levels deep translated the innermost code eight times; inlining a link of the
    chain saves one translation of everything below it.
    """
    options = dict(no_cpython_wrapper=True, no_cfunc_wrapper=True, inline="always" if inline else "never")
    def jit(f):
        return _jit(f, _InnerDispatcher, options, pipeline=_InnerCompiler, cache=False)
    return jit if fn is None else jit(fn)
