"""Does an answer call the very function the exercise asks the student to write?

Every exercise has a reference, mwnav's own implementation, and often a library function that
does the whole job (``np.unwrap`` for unwrapping yaws, ``mwnav.ordering.greedy`` for the greedy
order). An answer that only calls one of them passes every case and teaches nothing, so the
check looks at the names the answer's code uses (its own and those of the functions defined
inside it), follows them through the answer's globals, through modules and classes, and reports
the first that leads to a function the exercise names as its own.

It reads code, it does not run it: a determined student can hide a call (``getattr`` with a
computed name), but the honest shortcut, ``return ordering.greedy(...).order``, is caught with
the name of what was called.

Examples
--------
>>> import numpy as np
>>> def unwrap_yaw(yaws):
...     return np.unwrap(yaws)
>>> borrowed(unwrap_yaw, [np.unwrap])
'numpy.unwrap'
>>> def my_unwrap(yaws):
...     out = [yaws[0]]
...     for y in yaws[1:]:
...         out.append(y)
...     return np.array(out)
>>> borrowed(my_unwrap, [np.unwrap]) is None
True
"""

from __future__ import annotations

import contextlib
import importlib
import inspect
import types
from collections.abc import Callable, Iterable, Iterator
from typing import Any

__all__ = ["borrowed", "resolve"]

_DEPTH = 4  # mwnav.ordering.greedy.greedy: a module, a module, a module, the function


def resolve(dotted: str) -> Any:
    """The object a dotted name such as ``"mwnav.ordering.greedy"`` or ``"numpy.unwrap"`` names.

    Raises ``LookupError`` naming the part that does not exist (a lesson module's typo in its
    list of forbidden functions must fail loudly, not forbid nothing).
    """
    parts = dotted.split(".")
    try:
        obj = importlib.import_module(parts[0])
    except ImportError:
        raise LookupError(f"{dotted!r}: no module {parts[0]!r}") from None
    for k, name in enumerate(parts[1:], start=2):
        # An attribute first: ``mwnav.ordering.greedy`` is the function the package exports,
        # not the module of the same name; a submodule not imported yet is imported.
        if not hasattr(obj, name):
            with contextlib.suppress(ImportError):
                importlib.import_module(".".join(parts[:k]))
        if not hasattr(obj, name):
            raise LookupError(f"{dotted!r}: {'.'.join(parts[: k - 1])} has no {name!r}")
        obj = getattr(obj, name)
    return obj


def _code_names(code: types.CodeType) -> Iterator[str]:
    """Every global and attribute name the code uses, nested functions and lambdas included."""
    yield from code.co_names
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            yield from _code_names(const)


def _qualified(obj: Any) -> str:
    module = getattr(obj, "__module__", None) or ""
    name = getattr(obj, "__qualname__", None) or getattr(obj, "__name__", repr(obj))
    return f"{module}.{name}" if module else name


def _same(a: Any, b: Any) -> bool:
    # A bound method of a class counts as its function; numpy's ufuncs compare by identity.
    return a is b or getattr(a, "__func__", None) is b


def borrowed(answer: Callable[..., Any], forbidden: Iterable[Any]) -> str | None:
    """The dotted name of the first ``forbidden`` function the ``answer``'s code reaches, or None.

    Names are followed from the answer's globals (and closure) through modules and classes, up
    to four attribute steps (``mwnav.ordering.greedy.greedy``); any name the code uses may be
    the next step, so ``mwnav.ordering.greedy(...)`` and ``from mwnav import ordering`` then
    ``ordering.greedy(...)`` are both found, and so is a forbidden function handed in itself.
    """
    targets = list(forbidden)
    for target in targets:
        if _same(answer, target):
            return _qualified(target)
    code = getattr(answer, "__code__", None)
    if code is None or not targets:
        return None
    names = set(_code_names(code))
    scope = dict(getattr(answer, "__globals__", {}))
    for cell_name, cell in zip(code.co_freevars, answer.__closure__ or (), strict=False):
        try:
            scope[cell_name] = cell.cell_contents
        except ValueError:  # an empty cell: a name assigned later in the enclosing function
            continue
    frontier = [scope[name] for name in names if name in scope]
    seen: set[int] = set()
    for _ in range(_DEPTH):
        following = []
        for obj in frontier:
            if id(obj) in seen:
                continue
            seen.add(id(obj))
            for target in targets:
                if _same(obj, target):
                    return _qualified(target)
            # What is there, looked up without running the student's code: a module's namespace
            # and its public names (loading one is what the call would do anyway), a class's
            # attributes as stored (a property is not called).
            if isinstance(obj, types.ModuleType):
                public = getattr(obj, "__all__", ())  # a lazy package's names load on demand
                following.extend(
                    vars(obj)[name] if name in vars(obj) else getattr(obj, name)
                    for name in names
                    if name in vars(obj) or name in public
                )
            elif inspect.isclass(obj):
                for name in names:
                    with contextlib.suppress(AttributeError):
                        following.append(inspect.getattr_static(obj, name))
        frontier = following
    return None
