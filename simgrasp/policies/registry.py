"""Policy specs: how ``--policy`` (and the Python API) name a policy.

A spec has one of these forms, tried in this order:

- ``PATH`` (an existing file): a checkpoint, loaded by the loader of the *model type it
  stores* (its ``format`` field: ``simgrasp-detector`` is the oriented-anchor detector),
  whatever its suffix; :func:`register_checkpoint_format` adds a model type;
- ``NAME`` or ``NAME:ARG``: a registered policy (``oracle``, ``pca``), or one an installed
  package adds through the entry-point group ``simgrasp.policies`` (the entry point loads a
  factory); the factory is called with ``ARG`` (e.g. a weights path) or None;
- ``package.module:factory[:ARG]``: any importable factory, called the same way.

Any spec may be written ``LABEL=SPEC`` (``LABEL``: letters, digits and ``_.+-``): the label
names the policy in rows, folders and tables. Without one, the policy's own ``name`` is
used; where two policies of one command would share a name, :func:`unique_labels` derives
distinct ones from their paths (``runs/a/model.pt`` and ``runs/b/model.pt`` become ``a-model``
and ``b-model``).

A factory takes one optional string argument and returns a
:class:`~simgrasp.policies.base.Policy`; a plain function ``fn(view, rng)`` it returns is
wrapped as a :class:`~simgrasp.policies.base.NamedPolicy`. Anything else is a one-line
:class:`~simgrasp.errors.UserError` listing the valid names and forms.

:func:`make_policy` builds simgrasp's own policies (:func:`is_own_policy`) in this process
and runs any other in a child process (:class:`~simgrasp.policies.isolation.IsolatedPolicy`):
outside code cannot end, hang or cheat a run. :func:`build_policy` builds any in this
process (what that child runs).
"""

from __future__ import annotations

import importlib
import importlib.util
import re
from collections.abc import Callable
from dataclasses import dataclass, replace
from importlib import metadata
from pathlib import Path

from simgrasp.errors import UserError
from simgrasp.policies.base import NamedPolicy, Policy
from simgrasp.policies.isolation import IsolatedPolicy, PolicyLimits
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

FORMS = "NAME[:ARG], a checkpoint file, or package.module:factory[:ARG], each optionally LABEL=..."
#: ``LABEL=SPEC``: a label, then the spec.
LABELLED = re.compile(r"^([A-Za-z0-9][A-Za-z0-9_.+-]*)=(.+)$")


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
        given_label: the ``LABEL`` of ``LABEL=SPEC`` (None without one).
    """

    text: str
    kind: str
    target: str
    arg: str | None = None
    given_label: str | None = None

    @property
    def label(self) -> str:
        """A short name for rows and folders: the given label, else the name or factory, a
        checkpoint's file stem; with an argument, its file stem appended (``ggcnn-small``
        for ``ggcnn:weights/small.pt``)."""
        if self.given_label is not None:
            return self.given_label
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
    """The :class:`PolicySpec` of ``text`` (``LABEL=SPEC`` or a bare spec); a
    :class:`UserError` for one of no valid form."""
    labelled = LABELLED.match(text)
    if labelled is not None and not Path(text).expanduser().exists():
        label, spec = labelled.groups()
        return replace(_parse_bare_spec(spec), text=text, given_label=label)
    return _parse_bare_spec(text)


def _parse_bare_spec(text: str) -> PolicySpec:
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
    if rest and _looks_like_module(head):
        raise UserError(
            f"policy {text!r}: cannot import module {head!r} (is its package installed, or "
            f"its folder on PYTHONPATH?); {valid}"
        )
    if path.suffix in {".pt", ".pth", ".ckpt"}:
        raise UserError(f"checkpoint {str(path)!r} does not exist; {valid}")
    raise UserError(f"unknown policy {text!r}; {valid}")


def _looks_like_module(name: str) -> bool:
    """A dotted Python name (``pkg.mod``, ``my_policies``): what a ``module:factory`` spec
    starts with."""
    return all(part.isidentifier() for part in name.split("."))


def _importable(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def _qualified(spec: PolicySpec, depth: int) -> str:
    """``spec``'s label with ``depth`` more parts of where it comes from: a checkpoint's
    parent folders, a factory's module path (``runs/a/model.pt``, depth 1: ``a-model``)."""
    if spec.kind == "checkpoint":
        path = Path(spec.target).expanduser().resolve()
        parts = [p.name for p in path.parents if p.name][:depth][::-1]
        return "-".join([*parts, spec.label])
    if spec.kind == "module":
        module = spec.target.partition(":")[0].split(".")
        return "-".join([*module[-depth:], spec.label])
    return spec.label  # a name has no path: the clash is settled by position


def unique_labels(texts: list[str], names: list[str | None]) -> tuple[list[str], list[str]]:
    """Distinct labels for the policies ``texts`` name, whose own ``name`` attributes are
    ``names`` (None: none); and a note for each label that had to be derived.

    A given ``LABEL=`` is kept as it is (two equal ones are a :class:`UserError`); an
    unlabelled policy is named by its ``name``, or its spec's label; names that two policies
    share are qualified by their paths (:func:`_qualified`), and those that still clash (the
    same spec twice) get their position (``oracle-1``, ``oracle-2``).
    """
    specs = [parse_policy_spec(t) for t in texts]
    given = [s.given_label for s in specs if s.given_label is not None]
    if len(set(given)) != len(given):
        raise UserError(f"two policies have the same label: {', '.join(given)}")
    labels = [s.given_label or n or s.label for s, n in zip(specs, names, strict=True)]
    notes = []
    for depth in range(1, 8):
        clashing = [i for i, label in enumerate(labels) if labels.count(label) > 1]
        if not clashing:
            break
        for i in clashing:
            if specs[i].given_label is None:
                labels[i] = _qualified(specs[i], depth)
    clashes = {i for i, label in enumerate(labels) if labels.count(label) > 1}
    labels = [f"{label}-{i + 1}" if i in clashes else label for i, label in enumerate(labels)]
    for i, spec in enumerate(specs):
        if spec.given_label is None and labels[i] != (names[i] or spec.label):
            notes.append(f"{spec.text} is labelled {labels[i]} (write LABEL={spec.text} to choose)")
    return labels, notes


def make_labelled_policies(
    texts: list[str], limits: PolicyLimits = PolicyLimits()
) -> tuple[list[tuple[str, str, Policy]], list[str]]:
    """``(label, spec, policy)`` of each spec in ``texts`` with distinct labels
    (:func:`unique_labels`), and the notes on labels that had to be derived; an outside
    policy runs in a child process with ``limits`` (:func:`make_policy`)."""
    policies = [make_policy(text, limits) for text in texts]
    labels, notes = unique_labels(texts, [getattr(p, "name", None) for p in policies])
    return list(zip(labels, texts, policies, strict=True)), notes


def policy_label(text: str) -> str:
    """The label of the policy ``text`` names (see :attr:`PolicySpec.label`)."""
    return parse_policy_spec(text).label


def policy_source(text: str) -> Path | None:
    """The file the policy ``text`` loads, hashed into run.json (see :attr:`PolicySpec.source`)."""
    return parse_policy_spec(text).source


#: Where simgrasp's own policies and checkpoint loaders live (entry points included).
OWN_PACKAGE = "simgrasp."


def is_own_policy(text: str) -> bool:
    """Whether the policy ``text`` names is simgrasp's own (a registered name such as
    ``oracle`` or ``pca``, an entry point or checkpoint model type of simgrasp's package),
    which runs in the run's process; any other (``package.module:factory``, another
    package's entry point or checkpoint model type) is outside code, run in a child process
    (:mod:`.isolation`)."""
    spec = parse_policy_spec(text)
    if spec.kind == "registered":
        return True
    if spec.kind == "entry_point":
        return _entry_points()[spec.target].value.startswith(OWN_PACKAGE)
    if spec.kind == "checkpoint":
        model_type = checkpoint_model_type(Path(spec.target))
        if model_type in _CHECKPOINT_FORMATS:
            return True
        installed = metadata.entry_points(group=CHECKPOINT_ENTRY_POINT_GROUP)
        return any(ep.name == model_type and ep.value.startswith(OWN_PACKAGE) for ep in installed)
    return False


def make_policy(text: str, limits: PolicyLimits = PolicyLimits()) -> Policy:
    """The policy ``text`` names (module docstring): simgrasp's own in this process, any
    other as an :class:`~simgrasp.policies.isolation.IsolatedPolicy` in a child process
    with ``limits`` (built at once: a factory that fails is a one-line UserError)."""
    if is_own_policy(text):
        return build_policy(text)
    return IsolatedPolicy(text, build_policy, limits)


def build_policy(text: str) -> Policy:
    """The policy ``text`` names, built in this process whatever it is (what the child
    process of an isolated policy runs; :func:`make_policy` decides where)."""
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
