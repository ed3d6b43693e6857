"""Policy specs: how ``--policy`` (and the Python API) name a policy.

A spec has one of these forms, tried in this order:

- ``PATH`` (an existing file): a checkpoint, loaded by the loader of the *model type it
  stores* (its ``format`` field: ``simgrasp-detector`` is the oriented-anchor detector),
  whatever its suffix; :func:`register_checkpoint_format` adds a model type;
- ``NAME`` or ``NAME:ARG``: a registered policy (``oracle``, ``pca``), or one an installed
  package adds through the entry-point group ``simgrasp.policies`` (the entry point loads a
  factory); the factory is called with ``ARG`` (e.g. a weights path) or None;
- ``package.module:factory[:ARG]``: any importable factory, called the same way.

A factory takes one optional string argument and returns a
:class:`~simgrasp.policies.base.Policy`; a plain function ``fn(view, rng)`` it returns is
wrapped as a :class:`~simgrasp.policies.base.NamedPolicy`. Anything else is a one-line
:class:`~simgrasp.errors.UserError` listing the valid names and forms.
"""

from __future__ import annotations

import importlib
import importlib.util
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from simgrasp.errors import UserError
from simgrasp.policies.base import NamedPolicy, Policy
from simgrasp.registry import Registry
from simgrasp.resources import shipped_dir

#: The detector checkpoint simgrasp ships and runs when no ``--policy`` is given.
DEFAULT_CHECKPOINT = shipped_dir("policies") / "default.pt"

#: The entry-point group through which an installed package adds policies.
ENTRY_POINT_GROUP = "simgrasp.policies"
#: The entry-point group through which it adds checkpoint model types (the entry point's
#: name is the model type, and it loads ``loader(path) -> Policy``).
CHECKPOINT_ENTRY_POINT_GROUP = "simgrasp.checkpoint_formats"

PolicyFactory = Callable[[str | None], Policy]
CheckpointLoader = Callable[[Path], Policy]
_FACTORIES: Registry[PolicyFactory] = Registry("policy", "policies")
_CHECKPOINT_FORMATS: Registry[CheckpointLoader] = Registry("checkpoint model type")

FORMS = "NAME[:ARG], a checkpoint file, or package.module:factory[:ARG]"


def register_policy(name: str) -> Callable[[PolicyFactory], PolicyFactory]:
    """Decorator registering a factory ``factory(arg: str | None) -> Policy`` as ``name``."""
    return _FACTORIES.add(name)


def register_checkpoint_format(model_type: str) -> Callable[[CheckpointLoader], CheckpointLoader]:
    """Decorator registering ``loader(path) -> Policy`` for checkpoints whose ``format`` field
    is ``model_type``."""
    return _CHECKPOINT_FORMATS.add(model_type)


def _entry_points() -> dict[str, metadata.EntryPoint]:
    return {ep.name: ep for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}


def policy_names() -> tuple[str, ...]:
    """The names a spec may use: the registered policies, then installed packages'."""
    extra = sorted(set(_entry_points()) - set(_FACTORIES))
    return (*sorted(_FACTORIES), *extra)


@dataclass(frozen=True)
class PolicySpec:
    """A parsed spec.

    Attributes:
        text: the spec as given.
        kind: ``checkpoint``, ``registered``, ``entry_point`` or ``module``.
        target: the checkpoint path, the name, or ``package.module:factory``.
        arg: the factory's argument (None without one).
    """

    text: str
    kind: str
    target: str
    arg: str | None = None

    @property
    def label(self) -> str:
        """A short name for rows and folders: the name or factory, a checkpoint's file stem;
        with an argument, its file stem appended (``gg-cnn-small`` for
        ``ggcnn:weights/small.pt``)."""
        if self.kind == "checkpoint":
            return Path(self.target).stem
        base = self.target.rsplit(":", 1)[-1] if self.kind == "module" else self.target
        return base if self.arg is None else f"{base}-{Path(self.arg).stem}"

    @property
    def source(self) -> Path | None:
        """The file this spec loads (a checkpoint, or an argument naming a file): its sha256
        goes into run.json."""
        if self.kind == "checkpoint":
            return Path(self.target)
        if self.arg is not None and Path(self.arg).expanduser().is_file():
            return Path(self.arg).expanduser()
        return None


def parse_policy_spec(text: str) -> PolicySpec:
    """The :class:`PolicySpec` of ``text``; a :class:`UserError` for one of no valid form."""
    valid = f"valid: {', '.join(policy_names())}; or {FORMS}"
    if not text.strip():
        raise UserError(f"--policy is empty; {valid}")
    path = Path(text).expanduser()
    if path.is_dir():
        found = sorted(p.name for p in path.glob("*.pt"))[:3]
        inside = f" (it holds {', '.join(found)})" if found else ""
        raise UserError(f"--policy {str(path)!r} is a folder{inside}; give a checkpoint file")
    if path.is_file():
        return PolicySpec(text, "checkpoint", str(path))
    head, _, rest = text.partition(":")
    arg = rest or None
    if head in _FACTORIES:
        return PolicySpec(text, "registered", head, arg)
    if head in _entry_points():
        return PolicySpec(text, "entry_point", head, arg)
    if rest and _importable(head):
        factory, _, factory_arg = rest.partition(":")
        return PolicySpec(text, "module", f"{head}:{factory}", factory_arg or None)
    if path.suffix in {".pt", ".pth", ".ckpt"}:
        raise UserError(f"checkpoint {str(path)!r} does not exist; {valid}")
    raise UserError(f"unknown policy {text!r}; {valid}")


def _importable(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def policy_label(text: str) -> str:
    """The label of the policy ``text`` names (see :attr:`PolicySpec.label`)."""
    return parse_policy_spec(text).label


def policy_source(text: str) -> Path | None:
    """The file the policy ``text`` loads, hashed into run.json (see :attr:`PolicySpec.source`)."""
    return parse_policy_spec(text).source


def make_policy(text: str) -> Policy:
    """The policy ``text`` names (module docstring)."""
    spec = parse_policy_spec(text)
    if spec.kind == "checkpoint":
        return load_checkpoint_policy(Path(spec.target))
    if spec.kind == "registered":
        factory = _FACTORIES[spec.target]
    elif spec.kind == "entry_point":
        factory = _load_factory(spec, lambda: _entry_points()[spec.target].load())
    else:
        module, _, name = spec.target.partition(":")
        factory = _load_factory(spec, lambda: getattr(importlib.import_module(module), name))
    return _as_policy(factory(spec.arg), spec)


def _load_factory(spec: PolicySpec, load: Callable[[], object]) -> PolicyFactory:
    try:
        factory = load()
    except (ImportError, AttributeError) as error:
        raise UserError(f"policy {spec.text!r}: cannot load its factory ({error})") from None
    if not callable(factory):
        raise UserError(f"policy {spec.text!r}: {spec.target} is not callable")
    return factory  # type: ignore[return-value]


def _as_policy(made: object, spec: PolicySpec) -> Policy:
    if isinstance(made, Policy):
        return made
    if callable(made):
        return NamedPolicy(spec.label, made)  # type: ignore[arg-type]
    raise UserError(
        f"policy {spec.text!r}: its factory returned {type(made).__name__}, not a policy "
        "(an object with a name and __call__(view, rng))"
    )


def no_argument(name: str, arg: str | None) -> None:
    """Refuse an argument given to a policy that takes none."""
    if arg is not None:
        raise UserError(f"policy {name} takes no argument (got {name}:{arg})")


def checkpoint_model_type(path: Path) -> str:
    """The model type a checkpoint stores (its ``format`` field); a :class:`UserError` for a
    file that is not a checkpoint simgrasp can read."""
    from simgrasp.detectors.common.checkpoint_file import read_checkpoint_payload

    payload = read_checkpoint_payload(path, "simgrasp train")
    model_type = payload.get("format") if isinstance(payload, dict) else None
    if not isinstance(model_type, str):
        raise UserError(
            f"{path} stores no model type (a 'format' field); valid model types: "
            f"{', '.join(_CHECKPOINT_FORMATS)}"
        )
    return model_type


def load_checkpoint_policy(path: Path) -> Policy:
    """The policy of the checkpoint at ``path``, by the model type it stores (registered
    here, or by an installed package's ``simgrasp.checkpoint_formats`` entry point)."""
    model_type = checkpoint_model_type(path)
    if model_type not in _CHECKPOINT_FORMATS:
        installed = {
            ep.name: ep for ep in metadata.entry_points(group=CHECKPOINT_ENTRY_POINT_GROUP)
        }
        if model_type in installed:
            spec = PolicySpec(str(path), "checkpoint", str(path))
            loader = _load_factory(spec, installed[model_type].load)
            return _as_policy(loader(path), spec)  # type: ignore[arg-type]
    return _CHECKPOINT_FORMATS.lookup(model_type)(path)
