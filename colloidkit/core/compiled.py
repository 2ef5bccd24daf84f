"""Compiled kernels that compiled code takes as arguments, and the compiled state rate.

numba specialises a compiled function on the types of its arguments. A jitted function passed
as an argument is typed by its identity in the process, so a caller taking one is never found in
numba's on-disk cache (``cache=True`` compiles it again in every process). Here instead:

* ``kernel(f)`` wraps a jitted function in a ``Kernel``, whose numba type names the function
  (module and qualified name) and a digest of the source files of it and of every jitted function
  it calls: the same in every process, so callers taking it are cached, and changed by any edit
  of those files, so a cached caller never runs old code of the kernel.
* ``KernelSpec(function, args)`` binds a kernel to its X-independent arguments: ``spec(x)`` is
  ``function(x, args)``, in compiled code as in Python. Its numba type is computed once, so
  handing a spec to compiled code costs ~1 us (a tuple holding a kernel would be typed in Python
  at every call, ~100 us); ``args`` may hold specs (a lattice sum holds its pair function).

A component offers a compiled kernel by a method ``compiled_kernel() -> KernelSpec`` and names
the methods that kernel computes in ``compiled_methods``; ``kernel_spec(component)`` returns it
unless the component's class overrides one of those methods below the class that declares the
kernel (the kernel would not compute what the override does). The kernels' conventions:

* potential: ``spec(X) -> (V, n<xF>)``, what ``energy_and_stress`` returns (eqs. 3, 6);
* hydrodynamics: ``spec(X) -> R_TE`` (5x5, eq. 11), what ``resistance`` returns; it may raise a
  ``FloatingPointError`` subclass for a lattice it cannot handle (overlapping spheres);
* state rate: ``spec(y) -> dy/dt`` for y = [X.ravel(), Q] (``colloidkit.model.scene``).

A plugin may offer, through the hook ``colloidkit_compiled_rate``, a ``CompiledRate``: a state
rate that evaluates what ``Scene.instant`` computes component by component inside compiled code,
bit for bit (the tests compare both), so that the integrators' stage sweeps
(``integrators.rk.runge_kutta_stages``, ``integrators.rkc.chebyshev_sweep``) never return to
Python between stages.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import marshal
import pickle
import types as pytypes
from typing import Any

import numba
from numba.core import cgutils, serialize, types
from numba.core.datamodel import models, register_default
from numba.core.dispatcher import Dispatcher
from numba.core.imputils import lower_builtin, lower_constant
from numba.core.pythonapi import NativeValue, unbox
from numba.core.typing.templates import Signature

#: Every Kernel of the process by its identity (module.qualname@digest).
_KERNELS: dict[str, Kernel] = {}


@functools.cache
def _file_digest(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def _code_names(code: pytypes.CodeType) -> set[str]:
    """Global and attribute names read by ``code`` and the code objects nested in it."""
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, pytypes.CodeType):
            names |= _code_names(const)
    return names


def _jitted(value: Any) -> Dispatcher | None:
    if isinstance(value, Kernel):
        return value.dispatcher
    return value if isinstance(value, Dispatcher) else None


def _callees(func: pytypes.FunctionType) -> list[Dispatcher]:
    """The jitted functions ``func`` reads as globals or as attributes of a global module."""
    names = _code_names(func.__code__)
    found = []
    for name in names:
        value = func.__globals__.get(name)
        if isinstance(value, pytypes.ModuleType):
            found.extend(d for a in names if (d := _jitted(getattr(value, a, None))) is not None)
        elif (d := _jitted(value)) is not None:
            found.append(d)
    return found


def _closure_digest(func: pytypes.FunctionType) -> str:
    """Digest of the values a closure captures (numba compiles them in as constants), or of the
    closure's identity where they cannot be serialised (then callers are cached per process)."""
    if func.__closure__ is None:
        return ""
    cells = tuple(c.cell_contents for c in func.__closure__)
    try:
        data = serialize.dumps(cells)
    except (pickle.PicklingError, TypeError, AttributeError):
        data = repr(id(func)).encode()
    return hashlib.sha256(data).hexdigest()


def _identity(func: pytypes.FunctionType) -> str:
    """module.qualname@digest: the digest covers the source files of ``func`` and of every
    jitted function it calls, transitively (the bytecode where a file is missing), and the
    values closures among them capture."""
    parts, seen, stack = set(), set(), [func]
    while stack:
        f = stack.pop()
        if f in seen:
            continue
        seen.add(f)
        try:
            parts.add(_file_digest(inspect.getsourcefile(f)))
        except (TypeError, OSError):
            parts.add(hashlib.sha256(marshal.dumps(f.__code__)).hexdigest())
        parts.add(_closure_digest(f))
        stack.extend(d.py_func for d in _callees(f))
    digest = hashlib.sha256("".join(sorted(parts)).encode()).hexdigest()[:16]
    return f"{func.__module__}.{func.__qualname__}@{digest}"


class KernelType(types.Callable, types.Opaque):
    """numba type of a ``Kernel``: calls resolve to the jitted function the identity names."""

    def __init__(self, ident: str) -> None:
        self.ident = ident
        super().__init__(f"kernel({ident})")

    @property
    def key(self) -> str:
        return self.ident

    def __reduce__(self):
        return KernelType, (self.ident,)

    @property
    def dispatcher(self) -> Dispatcher:
        kernel = _KERNELS.get(self.ident)
        if kernel is None:
            raise ReferenceError(f"kernel {self.ident} is not loaded in this process")
        return kernel.dispatcher

    def get_call_type(self, context, args, kws):
        return types.Dispatcher(self.dispatcher).get_call_type(context, args, kws)

    def get_call_signatures(self):
        return self.dispatcher.nopython_signatures, True

    def get_impl_key(self, sig):
        return self.dispatcher.get_overload(sig.args)


register_default(KernelType)(models.OpaqueModel)


@unbox(KernelType)
def _unbox_kernel(typ, obj, c):
    return NativeValue(c.context.get_dummy_value())


@lower_constant(KernelType)
def _kernel_constant(context, builder, ty, pyval):
    return context.get_dummy_value()


class Kernel:
    """A numba-jitted function that compiled code may take as an argument (module docstring).

    Called from Python it is the jitted function itself; ``dispatcher`` is that function.
    """

    def __init__(self, dispatcher: Dispatcher) -> None:
        self.dispatcher = dispatcher

    @functools.cached_property
    def ident(self) -> str:
        """module.qualname@digest (computed at the first use, when every callee is defined)."""
        ident = _identity(self.dispatcher.py_func)
        _KERNELS[ident] = self
        return ident

    @functools.cached_property
    def _numba_type_(self) -> KernelType:
        return KernelType(self.ident)

    def __call__(self, *args: Any) -> Any:
        return self.dispatcher(*args)

    def __repr__(self) -> str:
        func = self.dispatcher.py_func
        return f"Kernel({func.__module__}.{func.__qualname__})"


def kernel(function: Any) -> Kernel:
    """``function`` as a Kernel: a Kernel as it is, a jitted function wrapped, a plain Python
    function jitted with ``cache=True`` first (usable as a decorator)."""
    if isinstance(function, Kernel):
        return function
    if not isinstance(function, Dispatcher):
        function = numba.njit(cache=True)(function)
    return Kernel(function)


class SpecType(types.Callable, types.Type):
    """numba type of a ``KernelSpec``: the kernel's type and the type of its bound arguments."""

    def __init__(self, function: KernelType, args: types.Type) -> None:
        self.function, self.args = function, args
        super().__init__(f"spec({function}, {args})")

    @property
    def key(self) -> tuple:
        return self.function, self.args

    def __reduce__(self):
        return SpecType, (self.function, self.args)

    def get_call_type(self, context, args, kws):
        sig = context.resolve_function_type(self.function, (*args, self.args), kws)
        return None if sig is None else Signature(sig.return_type, tuple(args), recvr=self)

    def get_call_signatures(self):
        return (), True

    def get_impl_key(self, sig):
        return SpecType


@register_default(SpecType)
class _SpecModel(models.StructModel):
    def __init__(self, dmm, fe_type: SpecType) -> None:
        super().__init__(dmm, fe_type, [("args", fe_type.args)])


@unbox(SpecType)
def _unbox_spec(typ, obj, c):
    bound = c.pyapi.object_getattr_string(obj, "args")
    native = c.unbox(typ.args, bound)
    c.pyapi.decref(bound)
    spec = cgutils.create_struct_proxy(typ)(c.context, c.builder)
    spec.args = native.value
    return NativeValue(spec._getvalue(), is_error=native.is_error, cleanup=native.cleanup)


@lower_builtin(SpecType, types.VarArg(types.Any))
def _call_spec(context, builder, sig, args):
    spec_type = sig.args[0]
    spec = cgutils.create_struct_proxy(spec_type)(context, builder, value=args[0])
    inner = context.typing_context.resolve_function_type(
        spec_type.function, (*sig.args[1:], spec_type.args), {})
    call = context.get_function(spec_type.function, inner)
    return call(builder, [*args[1:], spec.args])


class KernelSpec:
    """A kernel with its X-independent arguments bound: ``spec(x) = function(x, args)``.

    ``args`` is any value compiled code accepts (an array, a tuple, another spec, ...); it is
    typed here once, so it must not be changed afterwards.
    """

    __slots__ = ("function", "args", "_numba_type_")

    def __init__(self, function: Any, args: Any) -> None:
        self.function = kernel(function)
        self.args = args
        self._numba_type_ = SpecType(self.function._numba_type_, numba.typeof(args))

    def __call__(self, x: Any) -> Any:
        return self.function(x, self.args)

    def __repr__(self) -> str:
        return f"KernelSpec({self.function!r})"


def kernel_spec(component: Any) -> KernelSpec | None:
    """The compiled kernel ``component`` declares (``compiled_kernel()``), or None: also when
    its class overrides one of the declaring class's ``compiled_methods``."""
    cls = type(component)
    owner = next((c for c in cls.__mro__ if "compiled_kernel" in vars(c)), None)
    if owner is None:
        return None
    methods = getattr(owner, "compiled_methods", ())
    if any(getattr(cls, m) is not getattr(owner, m) for m in methods):
        return None
    return component.compiled_kernel()


class CompiledRate:
    """A compiled state rate ``rate(y) -> dy/dt`` (a ``KernelSpec``) and the evaluations the
    steppers' stage sweeps made of it in compiled code."""

    def __init__(self, rate: KernelSpec) -> None:
        self.rate = rate
        self.evaluations = 0

    def __repr__(self) -> str:
        return f"CompiledRate({self.rate!r}, evaluations={self.evaluations})"
