"""Every public function, method and class of ``ttbis_core`` documents its contract.

The public API of a module is every name not starting with ``_`` that the module defines
(functions, numba-compiled functions, classes, and the public methods and properties of those
classes) plus everything its ``__all__`` lists, wherever it is defined. The numpydoc rules:

* a public function, method, property or class has a docstring;
* every parameter of its signature (not ``self``/``cls``; ``*args``/``**kwargs`` documented
  as ``*args``/``**kwargs`` or ``args``/``kwargs``) is listed in a ``Parameters`` (or
  ``Other Parameters``) section; a class documents its constructor's parameters in its own
  docstring or in ``__init__``'s;
* a function that returns something (a ``return <value>`` in its body, or a return annotation
  other than ``None``) has a ``Returns`` section, a generator a ``Yields`` (or ``Returns``)
  section; properties and accessors without parameters whose name starts with ``is_``,
  ``has_`` or ``get_`` need only a one-line docstring;
* a class with public data attributes (dataclass fields, named-tuple fields, annotated class
  attributes, ``self.name = ...`` in its methods) lists them in an ``Attributes`` (or
  ``Parameters``) section; a dataclass field whose metadata has a non-empty ``doc`` (the
  parameter dataclasses of :mod:`ttbis_core.params`) counts as documented.

A numba-compiled function is checked through its ``py_func``. The test reports every failure
at once, one ``module.name: problem`` line each.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import importlib
import inspect
import pkgutil
import re
import textwrap
import types
from pathlib import Path

import pytest

import ttbis_core

PACKAGE = ttbis_core.__name__

#: modules not imported: running ``python -m ttbis_core`` is what ``__main__`` does on import
NOT_IMPORTED = {f"{PACKAGE}.__main__"}

#: parameter sections and attribute sections of a numpydoc docstring
PARAMETER_SECTIONS = {"Parameters", "Other Parameters"}
ATTRIBUTE_SECTIONS = {"Attributes", "Parameters", "Other Parameters"}
RETURN_SECTIONS = {"Returns", "Yields"}

#: a name that reads as a question or a getter: ``is_3d``, ``has_track``, ``get_name``
ACCESSOR = re.compile(r"^(is|has|get)_")

_UNDERLINE = re.compile(r"^-{3,}\s*$")
_SKIPPED_PARAMETERS = {"self", "cls"}


# --------------------------------------------------------------------------- numpydoc


def sections(doc: str | None) -> dict[str, list[str]]:
    """The numpydoc sections of a docstring: ``{title: lines of the section}``.

    A section is a title line followed by a line of at least three dashes; it runs to the
    next section. The text before the first section is under ``""``.
    """
    lines = inspect.cleandoc(doc or "").splitlines()
    found = {"": []}
    title = ""
    i = 0
    while i < len(lines):
        line = lines[i]
        if i + 1 < len(lines) and line.strip() and _UNDERLINE.match(lines[i + 1].strip()):
            title = line.strip()
            found.setdefault(title, [])
            i += 2
            continue
        found[title].append(line)
        i += 1
    return found


def entry_names(lines: list[str]) -> set[str]:
    """The names a ``Parameters``-like section documents.

    An entry starts at the section's indentation: ``name : type``, ``name`` alone, or
    several names at once (``x, y : float``). Leading ``*`` are kept and also dropped, so
    ``*args`` documents ``args``.
    """
    indented = [line for line in lines if line.strip()]
    if not indented:
        return set()
    base = min(len(line) - len(line.lstrip()) for line in indented)
    names = set()
    for line in indented:
        if len(line) - len(line.lstrip()) != base:
            continue
        head = line.strip().split(" :", 1)[0].split(":", 1)[0]
        for name in head.split(","):
            name = name.strip().strip("`")
            if name:
                names.update({name, name.lstrip("*")})
    return names


def documented(doc: str | None, titles: set[str]) -> set[str]:
    """The names listed in the sections ``titles`` of a docstring."""
    found = sections(doc)
    names = set()
    for title in titles & found.keys():
        names |= entry_names(found[title])
    return names


def has_section(doc: str | None, titles: set[str]) -> bool:
    """True when the docstring has one of the sections ``titles`` with some content."""
    found = sections(doc)
    return any(any(line.strip() for line in found.get(title, ())) for title in titles)


# --------------------------------------------------------------------------- inspection


def plain_function(obj):
    """The Python function behind ``obj`` (numba dispatcher, wrapper), or None."""
    obj = getattr(obj, "py_func", obj)  # numba.core.registry.CPUDispatcher
    if isinstance(obj, (staticmethod, classmethod)):
        obj = obj.__func__
    obj = inspect.unwrap(obj)
    return obj if isinstance(obj, types.FunctionType) else None


def own_doc(obj) -> str | None:
    """The docstring written for ``obj`` itself (not inherited, not generated)."""
    if isinstance(obj, type):
        doc = obj.__dict__.get("__doc__")
        generated = f"{obj.__name__}("  # @dataclass writes ``Name(field: type, ...)``
        if doc and dataclasses.is_dataclass(obj) and doc.startswith(generated):
            if doc.endswith(")") and "\n" not in doc:
                return None
        return doc
    function = plain_function(obj)
    return function.__doc__ if function is not None else getattr(obj, "__doc__", None)


def _function_node(function):
    """The ``ast`` node of a function's definition, or None without source."""
    try:
        source = textwrap.dedent(inspect.getsource(function))
    except (OSError, TypeError):
        return None
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            return node
    return None


def _body_nodes(node):
    """Every node of a function's body, not entering nested functions, lambdas or classes."""
    stack = list(node.body)
    while stack:
        child = stack.pop()
        yield child
        if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda, ast.ClassDef)):
            continue
        stack.extend(ast.iter_child_nodes(child))


def returns_value(function) -> bool:
    """True when the function returns or yields a value, by annotation or by its body."""
    annotation = inspect.signature(function).return_annotation
    if annotation not in (inspect.Signature.empty, None, "None", type(None)):
        return annotation not in ("NoReturn", "Never", "typing.NoReturn")
    node = _function_node(function)
    if node is None:
        return False
    for child in _body_nodes(node):
        if isinstance(child, (ast.Yield, ast.YieldFrom)):
            return True
        if isinstance(child, ast.Return) and child.value is not None:
            if not (isinstance(child.value, ast.Constant) and child.value.value is None):
                return True
    return False


def parameters(function, bound: bool) -> list[inspect.Parameter]:
    """The parameters to document: all but ``self``/``cls`` (the first one when ``bound``)."""
    params = list(inspect.signature(function).parameters.values())
    if bound and params and params[0].name in _SKIPPED_PARAMETERS:
        params = params[1:]
    return [p for p in params if p.name not in _SKIPPED_PARAMETERS]


def _missing_parameters(params, names):
    """The messages for the parameters not among the documented ``names``."""
    missing = []
    for p in params:
        star = {p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "")
        if p.name not in names and star + p.name not in names:
            missing.append(f"missing parameter '{star}{p.name}'")
    return missing


def check_function(obj, bound: bool = False) -> list[str]:
    """The problems of a function's (or method's) docstring."""
    function = plain_function(obj)
    if function is None:
        return []
    doc = own_doc(obj)
    if not (doc and doc.strip()):
        return ["no docstring"]
    params = parameters(function, bound)
    problems = _missing_parameters(params, documented(doc, PARAMETER_SECTIONS))
    accessor = not params and ACCESSOR.match(function.__name__)
    if returns_value(function) and not accessor and not has_section(doc, RETURN_SECTIONS):
        problems.append("missing Returns section")
    return problems


def _self_attributes(cls) -> set[str]:
    """Names the methods of ``cls`` set on their instance (``self.name = ...``)."""
    names = set()
    for member in vars(cls).values():
        function = plain_function(member)
        node = _function_node(function) if function is not None else None
        if node is None or not node.args.args or isinstance(member, (staticmethod, classmethod)):
            continue
        this = node.args.args[0].arg
        for child in _body_nodes(node):
            if isinstance(child, ast.Assign):
                targets = child.targets
            elif isinstance(child, (ast.AnnAssign, ast.AugAssign)):
                targets = [child.target]
            else:
                continue
            for target in targets:
                for part in ast.walk(target):  # also ``self.a, self.b = ...``
                    if (
                        isinstance(part, ast.Attribute)
                        and isinstance(part.value, ast.Name)
                        and part.value.id == this
                    ):
                        names.add(part.attr)
    return names


def data_attributes(cls) -> dict[str, bool]:
    """Public data attributes of ``cls``: ``{name: documented by field metadata}``."""
    found = {}
    if dataclasses.is_dataclass(cls):
        for f in dataclasses.fields(cls):
            found[f.name] = bool(str(f.metadata.get("doc", "")).strip())
    for name in getattr(cls, "_fields", ()):  # named tuples
        found.setdefault(name, False)
    for name, annotation in cls.__dict__.get("__annotations__", {}).items():
        if "ClassVar" not in str(annotation):
            found.setdefault(name, False)
    for name in sorted(_self_attributes(cls)):
        found.setdefault(name, False)
    return {name: meta for name, meta in found.items() if not name.startswith("_")}


def _constructor(cls):
    """The ``__init__`` of ``cls``, when it or a base of the package defines it, or None.

    A built-in ``__init__`` (``object``, exceptions) has no parameters to document; one
    inherited from another library is that library's contract.
    """
    for base in cls.__mro__:
        init = base.__dict__.get("__init__")
        if init is None:
            continue
        ours = base.__module__ in (cls.__module__, PACKAGE) or base.__module__.startswith(
            PACKAGE + "."
        )
        return init if isinstance(init, types.FunctionType) and ours else None
    return None


def check_class(cls) -> list[str]:
    """The problems of a class's docstring (its constructor and its data attributes)."""
    doc = own_doc(cls)
    if not (doc and doc.strip()):
        return ["no docstring"]
    problems = []
    attributes = data_attributes(cls)
    names = documented(doc, ATTRIBUTE_SECTIONS)
    for name, by_metadata in attributes.items():
        if not by_metadata and name not in names:
            problems.append(f"missing attribute '{name}'")
    init = _constructor(cls)
    if init is not None:
        init_names = names | documented(init.__doc__, PARAMETER_SECTIONS)
        params = [p for p in parameters(init, bound=True) if p.name not in attributes]
        problems += _missing_parameters(params, init_names)
    return problems


def _members(cls):
    """Public methods and properties of ``cls`` and of its private bases of the package."""
    seen = set()
    for base in cls.__mro__:
        if base is not cls and not (
            base.__module__.startswith(PACKAGE) and base.__name__.startswith("_")
        ):
            continue
        for name, member in vars(base).items():
            if name.startswith("_") or name in seen:
                continue
            seen.add(name)
            yield name, member


def check_member(member) -> list[str] | None:
    """The problems of a method or property; None when ``member`` is neither."""
    if isinstance(member, (property, functools.cached_property)):
        getter = member.fget if isinstance(member, property) else member.func
        doc = member.__doc__ or getattr(getter, "__doc__", None)
        return [] if doc and doc.strip() else ["no docstring"]
    if isinstance(member, staticmethod):
        return check_function(member.__func__)
    if isinstance(member, classmethod):
        return check_function(member.__func__, bound=True)
    if plain_function(member) is not None:
        return check_function(member, bound=True)
    return None


# --------------------------------------------------------------------------- the package


def module_names() -> list[str]:
    """Every module of the package, subpackages included.

    A subpackage that fails to import is still listed (and reported when it is imported).
    """
    names = [PACKAGE]
    walk = pkgutil.walk_packages(ttbis_core.__path__, PACKAGE + ".", onerror=lambda name: None)
    for info in walk:
        names.append(info.name)
    return sorted(set(names))


def _is_api(obj) -> bool:
    """A function, numba-compiled function or class (not data, not a module)."""
    return isinstance(obj, type) or plain_function(obj) is not None


def public_api(module) -> dict[str, object]:
    """``{qualified name: object}``: what the module defines publicly, and its ``__all__``."""
    api = {}
    for name, obj in vars(module).items():
        if name.startswith("_") or not _is_api(obj):
            continue
        if getattr(obj, "__module__", None) == module.__name__:
            api[f"{module.__name__}.{name}"] = obj
    for name in getattr(module, "__all__", ()):
        obj = getattr(module, name, None)
        if _is_api(obj):
            home = getattr(obj, "__module__", None) or module.__name__
            api[f"{home}.{getattr(obj, '__qualname__', name)}"] = obj
    return api


def problems_of(qualified: str, obj) -> list[str]:
    """Every ``qualified.name: problem`` line of one object (with its members)."""
    if not isinstance(obj, type):
        return [f"{qualified}: {p}" for p in check_function(obj)]
    lines = [f"{qualified}: {p}" for p in check_class(obj)]
    for name, member in _members(obj):
        for p in check_member(member) or ():
            lines.append(f"{qualified}.{name}: {p}")
    return lines


def package_problems() -> tuple[list[str], int]:
    """Every problem of the package, and the number of objects checked."""
    problems, api = [], {}
    for name in module_names():
        if name in NOT_IMPORTED:
            continue
        try:
            module = importlib.import_module(name)
        except Exception as error:  # a module that does not import is reported, not skipped
            problems.append(f"{name}: import failed: {type(error).__name__}: {error}")
            continue
        for name in getattr(module, "__all__", ()):
            if not hasattr(module, name):
                problems.append(f"{module.__name__}: __all__ lists '{name}', which it lacks")
        api.update(public_api(module))
    for qualified, obj in sorted(api.items()):
        problems += problems_of(qualified, obj)
    return problems, len(api)


# --------------------------------------------------------------------------- tests


def test_public_api_is_documented():
    """No public function, method or class of ttbis_core lacks its numpydoc contract."""
    problems, checked = package_problems()
    assert checked > 50, f"only {checked} public objects found: is the walk broken?"
    if problems:
        pytest.fail(
            f"{len(problems)} problems in {checked} public objects:\n" + "\n".join(problems),
            pytrace=False,
        )


def test_walk_covers_subpackages():
    """The walk reaches every module file of the package, subpackages included."""
    names = set(module_names())
    root = Path(ttbis_core.__path__[0])
    files = [p for p in root.rglob("*.py") if "__pycache__" not in p.parts]
    expected = set()
    for path in files:
        parts = path.relative_to(root).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        expected.add(".".join((PACKAGE, *parts)))
    assert expected - names == set(), "module files the walk misses (a folder without __init__?)"


# the checker itself, on small examples


def _numpydoc(a, b=1, *args, **kwargs):
    """Sum.

    Parameters
    ----------
    a, b : int
        The numbers.
    *args
        More.
    **kwargs
        Ignored.

    Returns
    -------
    int
    """
    return a + b + sum(args)


def _undocumented(a, b):
    """Only a summary."""
    return a + b


def _no_return(a):
    """Print ``a``.

    Parameters
    ----------
    a : object
        What to print.
    """
    print(a)


@dataclasses.dataclass
class _Fields:
    """Two fields, one documented."""

    x: float
    y: float = dataclasses.field(default=0.0, metadata={"doc": "by metadata"})


@dataclasses.dataclass
class _NoDoc:
    z: int


class _Accessors:
    """A class with an accessor, a property and an undocumented method.

    Parameters
    ----------
    value : float
        Stored as ``value``.

    Attributes
    ----------
    value : float
        The value.
    """

    def __init__(self, value):
        self.value = value

    @property
    def double(self):
        """Twice the value."""
        return 2 * self.value

    def is_positive(self):
        """True for a positive value."""
        return self.value > 0

    def scaled(self, factor):
        return factor * self.value


@pytest.mark.parametrize(
    "obj, expected",
    [
        (_numpydoc, []),
        (
            _undocumented,
            ["missing parameter 'a'", "missing parameter 'b'", "missing Returns section"],
        ),
        (_no_return, []),
    ],
)
def test_checker_on_functions(obj, expected):
    """Parameters (grouped, starred) and Returns are parsed as numpydoc writes them."""
    assert check_function(obj) == expected


def test_checker_on_classes():
    """Fields, metadata docs, generated docstrings, accessors and methods."""
    assert check_class(_Fields) == ["missing attribute 'x'"]
    assert check_class(_NoDoc) == ["no docstring"]
    # the property and the accessor need no Returns; the method needs a docstring
    assert problems_of("m._Accessors", _Accessors) == ["m._Accessors.scaled: no docstring"]


def test_checker_on_numba():
    """A numba-compiled function is checked through its ``py_func``."""
    numba = pytest.importorskip("numba")

    @numba.njit(cache=False)
    def kernel(x, y):
        """Product.

        Parameters
        ----------
        x : float
            One.
        """
        return x * y

    assert check_function(kernel) == ["missing parameter 'y'", "missing Returns section"]
