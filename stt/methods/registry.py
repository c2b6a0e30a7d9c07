"""The method registry and the [`TubeMethod`][stt.methods.registry.TubeMethod] protocol (see [`stt.methods`][stt.methods]);
light by construction: the built-in methods are imported by name on first use."""

from __future__ import annotations

import importlib
import os
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import Any, Mapping, Protocol, Sequence

from ..core.names import name_problem
from ..tracking.records import ControlRun

__all__ = ["TubeMethod", "MethodResult", "Variant", "UnknownMethod", "PluginError", "BUILTIN", "register", "get", "names",
           "replaced_by", "section_schemas", "style", "ControllerMethod", "ControlRun", "CONTROLLERS", "get_controller",
           "controller_names", "display", "ENTRY_POINTS", "entry_point_names", "ROLES", "role", "with_role", "Comparison",
           "comparison", "check_comparison", "declared", "prose_name", "published_keys", "default_comparison"]

#: Built-in methods: name -> "module:attribute" of the ``TubeMethod`` object.
BUILTIN = {
    "proposed": "stt.methods.proposed.method:METHOD",
    "das": "stt.methods.das.method:METHOD",
}

#: Built-in controller methods (``ControllerMethod``: no tube, a closed-loop run per
#: scenario): name -> "module:attribute". Kept apart from ``BUILTIN``, so every caller that
#: reads tubes (``methods:``, ``--method``, sweeps, certificates) sees tube methods only.
CONTROLLERS = {
    "cbf_qp": "stt.methods.peers.cbf_qp:METHOD",
    "nmpc": "stt.methods.peers.nmpc:METHOD",
    "realtime_stt": "stt.methods.peers.realtime_stt:METHOD",
}

#: A display label and colour for a method object that declares none (a plugin's).
_DEFAULT_COLOUR = "#000000"

#: The roles a tube method may declare (its ``role`` attribute) in the paper's comparison:
#: the ``subject`` is the tube whose claims C1 and C4 are judged (it gets the saturated run and
#: the disturbance runs); a ``baseline`` is what it is compared with (C2, C5), the effort
#: reduction C3 is the subject's against each baseline's. A method without ``role`` takes
#: part only where a config's ``comparison`` section names it (docs/design.md section 4).
ROLES = ("subject", "baseline")

#: Environment variable naming modules that register further methods.
PLUGINS_ENV = "STT_METHOD_PLUGINS"
#: Entry-point group of installed method plugins: ``name = "module:attribute"`` of a
#: ``TubeMethod`` object (or a class, instantiated without arguments) whose ``name`` is ``name``.
ENTRY_POINTS = "stt.methods"


@dataclass(frozen=True)
class Variant:
    """A named reading of a method, the runs called ``<method>-<suffix>``: its display and,
    for a variant that studies synthesize or run as a method of their own, the ``overrides``
    of the method's config section (``synthesis.<name>`` or ``controllers.<name>``). Without
    overrides it is a way of running the same tube (its saturated run), shown apart only."""

    label: str
    colour: str
    overrides: Mapping[str, Any] | None = None


@dataclass(frozen=True, kw_only=True)
class MethodResult:
    """A synthesized tube (``stt.core.tube`` object), the solver's statistics and, once
    ``stt.synthesize`` or a tube file has named it, the ``method`` block:
    ``{"name", "w_min", "alpha_mode"}`` ([`TubeMethod.certificate_reading`][stt.methods.registry.TubeMethod.certificate_reading])."""

    tube: Any
    stats: dict = field(default_factory=dict)
    method: dict | None = None

    @property
    def status(self) -> str:
        return str(self.stats.get("status", ""))


class TubeMethod(Protocol):
    """What a tube method provides (see the module docstring): the attributes below and the
    methods ``check``, ``certificate_reading`` and ``synthesize``. ``label`` and ``colour``
    (figures, the leaderboard) are optional: a method without them is drawn under its name in black.
    So is ``variants``, ``{suffix: Variant}`` for the runs named ``<name>-<suffix>``
    (a saturated run, another reading of the method, [`Variant`][stt.methods.registry.Variant]): [`style`][stt.methods.registry.style]
    reads them, so no figure or table keeps its own list of methods. A method may also explain
    why it found no tube: ``diagnose(scenario) -> list[str]`` ([`stt.api.diagnose`][stt.api.diagnose]; the
    lines are attached to its ``SynthesisError``)."""

    name: str
    """Name in ``methods:``, ``--method`` and ``synthesis.<name>`` (an ASCII identifier: it names files)."""
    options_type: type
    """Frozen dataclass of the method's options, with ``from_section(section)``: the validated
    ``synthesis.<name>`` mapping (schema defaults filled in) to the options."""
    reads: tuple[str, ...]
    """Dotted config keys the synthesis reads (``task``, ``controller.u_max``, ``synthesis.<name>``, ...):
    what a workflow rule passes it, so a change elsewhere does not rerun it."""
    section_schema: Mapping[str, Any] | None
    """JSON Schema of ``synthesis.<name>`` for a method whose section the schema file does not
    describe (``None`` for the built-in ones). A plugin gives one: a config's ``synthesis.<name>``
    is validated against it and its defaults are filled in."""
    role: str | None
    """Optional: the role it plays in the comparison by default (``ROLES``: ``subject`` or
    ``baseline``); a config's ``comparison`` section overrides it ([`comparison`][stt.methods.registry.comparison])."""
    tube_kind: str | None
    """Optional: the ``kind`` of the tubes it makes (``bernstein``, ``monomial_bounds``); a tube
    file whose ``method`` block names the method must be of that kind."""

    def check(self, options: Any, task: Any) -> None:
        """Raise ``ValueError`` (naming the key) when ``options`` cannot serve ``task``."""
        ...

    def certificate_reading(self, options: Any) -> dict:
        """``{"w_min": ..., "alpha_mode": ...}``: the half-width the method guarantees and
        the reading of ``alpha`` (eq. ``stt_opt_actuator_constraints``) its tube is checked with."""
        ...

    def synthesize(self, scenario: Any) -> MethodResult:
        """A tube for ``scenario``; raise [`stt.core.errors.SynthesisError`][stt.core.errors.SynthesisError] when infeasible."""
        ...


class ControllerMethod(Protocol):
    """A method that produces no tube: a feedback law run online on a scenario (docs/design.md
    section 17). Its options live in ``controllers.<name>``."""

    name: str
    #: Display label and colour (figures and the leaderboard read them from the method).
    label: str
    colour: str
    options_type: type
    reads: tuple[str, ...]
    section_schema: Mapping[str, Any] | None

    def check(self, options: Any, task: Any) -> None:
        """Raise ``ValueError`` (naming the key) when ``options`` cannot serve ``task``."""
        ...

    def options(self, scenario: Any) -> Any:
        """The options of ``controllers.<name>`` in ``scenario.config`` (absent keys: the defaults)."""
        ...

    def controller(self, scenario: Any) -> Any:
        """The online law for ``scenario``: an object with ``setup_s`` (offline seconds: building
        its solver), ``command(t, x) -> u`` and ``counts`` (its solver events so far)."""
        ...


class UnknownMethod(ValueError):
    """A method name that is not registered."""


class PluginError(ValueError):
    """A plugin that cannot be loaded (a module named in ``STT_METHOD_PLUGINS`` or an entry point
    of the ``stt.methods`` group); the message names it."""


_REGISTRY: dict[str, TubeMethod] = {}
#: Built-in names a plugin replaced (``register(..., replace=True)``) -> the plugin's module.
_REPLACED: dict[str, str] = {}
_plugins_loaded = False
_plugin_error: PluginError | None = None
_loading: str | None = None


def plugin_modules() -> tuple[str, ...]:
    """The modules named in ``STT_METHOD_PLUGINS`` (comma-separated), in order."""
    return tuple(filter(None, (p.strip() for p in os.environ.get(PLUGINS_ENV, "").split(","))))


def _load_plugins() -> None:
    """Import every plugin once (the modules of ``STT_METHOD_PLUGINS``, then the entry points of
    ``stt.methods`` by name); the first failure is kept and raised on every later use."""
    global _plugins_loaded, _plugin_error, _loading
    if _plugin_error is not None:
        raise _plugin_error
    if _plugins_loaded:
        return
    _plugins_loaded = True
    for module in plugin_modules():
        _loading = module
        try:
            importlib.import_module(module)
        except (Exception, SystemExit) as exc:  # a plugin is foreign code: whatever it raises is a bad setting
            _plugin_error = PluginError(f"{PLUGINS_ENV}: plugin {module!r} cannot be loaded ({_reason(exc)})")
            raise _plugin_error from None
        finally:
            _loading = None
    for ep in sorted(entry_points(group=ENTRY_POINTS), key=lambda e: e.name):
        _loading = ep.value.split(":")[0]
        try:
            _register_entry_point(ep)
        except (Exception, SystemExit) as exc:
            _plugin_error = PluginError(f"entry point {ep.name} = {ep.value!r} (group {ENTRY_POINTS}) cannot be loaded "
                                        f"({_reason(exc)})")
            raise _plugin_error from None
        finally:
            _loading = None


def _reason(exc: BaseException) -> str:
    return " ".join(f"{type(exc).__name__}: {exc}".split())


def _register_entry_point(ep) -> None:
    method = ep.load()
    if isinstance(method, type):
        method = method()
    if getattr(method, "name", None) != ep.name:
        raise ValueError(f"the entry point's name must be the method's name, which is {getattr(method, 'name', None)!r}")
    register(method)


def entry_point_names() -> tuple[str, ...]:
    """The method names installed packages declare in the ``stt.methods`` entry-point group (not loaded)."""
    return tuple(sorted(ep.name for ep in entry_points(group=ENTRY_POINTS)))


def register(method: TubeMethod, *, replace: bool = False) -> TubeMethod:
    """Add ``method`` to the registry; a second method of the same name is refused unless
    ``replace``. A replaced built-in is marked in every tube and log it makes ([`replaced_by`][stt.methods.registry.replaced_by])."""

    name = getattr(method, "name", None)
    if not isinstance(name, str) or not name.isidentifier() or name_problem(name) is not None:
        raise ValueError(f"register: a method needs an ASCII identifier as its name (it names files), got {name!r}")
    for attr in ("options_type", "reads", "section_schema", "check", "certificate_reading", "synthesize"):
        if not hasattr(method, attr):
            raise ValueError(f"register: method {name!r} lacks {attr!r} (see stt.methods.TubeMethod)")
    if not replace and (name in BUILTIN or name in _REGISTRY) and _REGISTRY.get(name) is not method:
        raise ValueError(f"register: a method named {name!r} is already registered")
    if name in BUILTIN:
        _REPLACED[name] = _loading or getattr(type(method), "__module__", "?")
    _REGISTRY[name] = method
    return method


def replaced_by(name: str) -> str | None:
    """The module that replaced the built-in method ``name``, or ``None`` (the package's own)."""
    _load_plugins()
    return _REPLACED.get(name)


def names() -> tuple[str, ...]:
    """Registered method names: the built-in ones first, then the others in registration order."""
    _load_plugins()
    return tuple(BUILTIN) + tuple(n for n in _REGISTRY if n not in BUILTIN)


def get(name: str) -> TubeMethod:
    """The registered method ``name``; [`UnknownMethod`][stt.methods.registry.UnknownMethod] lists the registered ones."""
    _load_plugins()
    if name in _REGISTRY:
        return _REGISTRY[name]
    if name in BUILTIN:
        module, attr = BUILTIN[name].split(":")
        method = getattr(importlib.import_module(module), attr)
        _REGISTRY[name] = method
        return method
    raise UnknownMethod(f"unknown method {name!r} (registered: {', '.join(names())})")


def section_schemas() -> dict[str, Mapping[str, Any]]:
    """The ``synthesis.<name>`` schemas that registered methods bring themselves."""
    out = {}
    for name in names():
        schema = get(name).section_schema
        if schema is not None:
            out[name] = schema
    return out


def controller_names() -> tuple[str, ...]:
    """The registered controller methods (``CONTROLLERS``)."""
    return tuple(CONTROLLERS)


def get_controller(name: str) -> ControllerMethod:
    """The controller method ``name``; [`UnknownMethod`][stt.methods.registry.UnknownMethod] lists the registered ones."""
    if name not in CONTROLLERS:
        raise UnknownMethod(f"unknown controller method {name!r} (registered: {', '.join(CONTROLLERS)})")
    module, attr = CONTROLLERS[name].split(":")
    return getattr(importlib.import_module(module), attr)


def display(name: str) -> tuple[str, str]:
    """``(label, colour)`` a tube or controller method declares (its name and black if none)."""
    method = get_controller(name) if name in CONTROLLERS else get(name)
    return str(getattr(method, "label", name)), str(getattr(method, "colour", _DEFAULT_COLOUR))


def style(run: str) -> tuple[str, str] | None:
    """``(label, colour)`` of a run name as figures and tables show it: a method's own, a
    variant its method declares (``<method>-<variant>``, the method's ``variants``), the
    method's colour with the variant beside its label for an undeclared one; ``None`` when
    no registered method is named (the caller picks)."""
    key = run.replace("-", "_")
    if run in names() or key in CONTROLLERS:
        return display(run if run in names() else key)
    for base in sorted([*names(), *CONTROLLERS], key=len, reverse=True):
        for sep in ("-", "_"):
            if run.startswith(base.replace("_", sep) + "-"):
                variant = run[len(base) + 1:]
                method = get_controller(base) if base in CONTROLLERS else get(base)
                declared = getattr(method, "variants", {}).get(variant)
                label, colour = display(base)
                return (declared.label, declared.colour) if declared else (f"{label} ({variant})", colour)
    return None


def declared(name: str, attr: str, default: Any = None) -> Any:
    """What the tube method ``name`` declares as ``attr`` (``default`` when it declares nothing)."""
    return getattr(get(name), attr, default)


def role(name: str) -> str | None:
    """The role the tube method ``name`` declares (``ROLES``), ``None`` if it declares none."""
    value = declared(name, "role")
    return str(value) if value is not None else None


def prose_name(name: str) -> str:
    """How a report's sentences name the method ``name``: its ``prose_name``, else its label."""
    return str(declared(name, "prose_name", display(name)[0]))


def published_keys() -> dict[str, str]:
    """``{method: key}`` of the methods whose numbers the paper published: ``published_key``, the
    method's column in the published effort table (``reference/paper_published.json``)."""
    return {m: str(declared(m, "published_key")) for m in names() if declared(m, "published_key") is not None}


def with_role(wanted: str, among: Sequence[str] | None = None) -> tuple[str, ...]:
    """The registered tube methods (or those of ``among``, in its order) that declare the role ``wanted``."""
    if wanted not in ROLES:
        raise ValueError(f"unknown role {wanted!r} (roles: {', '.join(ROLES)})")
    pool = names() if among is None else [m for m in among if m in names()]
    return tuple(m for m in pool if role(m) == wanted)


@dataclass(frozen=True)
class Comparison:
    """Who is compared with whom: the ``subject`` (``None`` when the run builds none) and the
    ``baselines``, tube method names. ``baseline`` is the first baseline (``None`` if none)."""

    subject: str | None
    baselines: tuple[str, ...] = ()

    @property
    def baseline(self) -> str | None:
        return self.baselines[0] if self.baselines else None

    @property
    def complete(self) -> bool:
        """Whether there is a subject and a baseline to compare it with."""
        return self.subject is not None and bool(self.baselines)


def comparison(config: Mapping[str, Any] | None = None, *, methods: Sequence[str] | None = None) -> Comparison:
    """The comparison of a config: its ``comparison`` section's ``subject`` and ``baselines``
    where given, otherwise the methods of ``methods`` (default: the config's ``methods``, else
    every registered one) that declare the role (the first subject, every baseline)."""
    config = config or {}
    section = config.get("comparison") or {}
    pool = list(methods if methods is not None else config.get("methods") or names())
    if "subject" in section:
        subject = section["subject"]
    else:
        subjects = with_role("subject", pool)
        subject = subjects[0] if subjects else None
    if "baselines" in section:
        baselines = tuple(section["baselines"])
    else:
        baselines = tuple(m for m in with_role("baseline", pool) if m != subject)
    return Comparison(subject, baselines)


def default_comparison() -> Comparison:
    """The comparison of the built-in methods by their roles (the paper's: ``proposed`` against
    ``das``): what a study that runs built-in methods only compares, and whose subject it tracks
    under disturbances."""
    return comparison(methods=tuple(BUILTIN))


def check_comparison(config: Mapping[str, Any]) -> None:
    """Refuse (``ValueError`` naming ``comparison.subject`` or ``comparison.baselines[i]``) a
    ``comparison`` section that names a method that is not registered or not in ``methods``, or
    the subject among its baselines."""
    section = config.get("comparison") or {}
    built = list(config.get("methods") or names())
    named = ([("comparison.subject", section["subject"])] if "subject" in section else []) + [
        (f"comparison.baselines[{i}]", b) for i, b in enumerate(section.get("baselines") or [])]
    for key, name in named:
        if name not in names():
            raise ValueError(f"{key}: unknown method {name!r} (registered: {', '.join(names())})")
        if name not in built:
            raise ValueError(f"{key}: {name!r} is not built by this run (methods: {', '.join(built)})")
    if "subject" in section and section["subject"] in (section.get("baselines") or []):
        raise ValueError(f"comparison.baselines: the subject {section['subject']!r} cannot be its own baseline")
