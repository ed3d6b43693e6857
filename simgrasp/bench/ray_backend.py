"""Trials on a Ray cluster (``--backend ray [--address ADDR]``), the run folder kept here.

The driver (this process) keeps the run folder as with local workers (:mod:`.workers`): it
is the one writer, and takes results in the order it submitted the tasks, so the rows are
those of a one-process run, in its order. Each of ``workers`` Ray actors (default: one per
CPU of the cluster) holds a policy built once from its spec and runs one object's pending
trials per task (or one clutter scene).

Nothing is assumed shared between the machines but the installed packages (simgrasp, and
an outside policy's package, on every node). What a trial reads from disk is shipped by
content: every mesh file of an object and the file a policy spec loads (a checkpoint) go
into Ray's object store once per sha256, and an actor writes each to its node's cache
(``<cache>/ray_files/<sha256>/<name>``) before it uses it. Ground truth and posed meshes
are then computed and cached on each node as here. A trial's traceback is returned with
its rows and appended to the driver's ``errors.log``. ``--save-media`` is local only.

``ray`` is an optional dependency: ``pip install -e ".[ray]"``.
"""

from __future__ import annotations

import hashlib
import tempfile
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from simgrasp.errors import UserError
from simgrasp.groundtruth.candidate_cache import default_cache_dir
from simgrasp.objects.asset import ObjectAsset
from simgrasp.policies.base import Policy
from simgrasp.policies.registry import parse_policy_spec


@dataclass(frozen=True)
class RayBackend:
    """Where Ray runs the trials.

    Attributes:
        address: the cluster to join: None starts a local Ray runtime on this machine;
            ``"auto"`` joins the cluster this machine's ``ray start`` belongs to; or a
            head node's ``host:port``.
    """

    address: str | None = None


@dataclass(frozen=True)
class ShippedFile:
    """A file in Ray's object store: its sha256, its name, and the object reference."""

    sha256: str
    name: str
    ref: Any

    def materialise(self, cache: Path) -> Path:
        """The file written under ``cache`` (once per content), its path returned."""
        import ray

        path = cache / "ray_files" / self.sha256 / self.name
        if not path.is_file():
            path.parent.mkdir(parents=True, exist_ok=True)
            partial = path.with_suffix(path.suffix + ".part")
            partial.write_bytes(ray.get(self.ref))
            partial.replace(path)
        return path


class _FileStore:
    """The driver's side: each distinct file content put into the object store once."""

    def __init__(self) -> None:
        self._by_path: dict[Path, ShippedFile] = {}
        self._by_sha: dict[str, Any] = {}

    def ship(self, path: Path) -> ShippedFile:
        import ray

        path = Path(path)
        if path not in self._by_path:
            data = path.read_bytes()
            sha = hashlib.sha256(data).hexdigest()
            if sha not in self._by_sha:
                self._by_sha[sha] = ray.put(data)
            self._by_path[path] = ShippedFile(sha, path.name, self._by_sha[sha])
        return self._by_path[path]


@dataclass(frozen=True)
class _ShippedAsset:
    asset: ObjectAsset
    visual: ShippedFile
    collision: tuple[ShippedFile, ...]

    def local(self, cache: Path) -> ObjectAsset:
        """The asset with its meshes at their shipped copies on this node."""
        return replace(
            self.asset,
            visual_mesh=self.visual.materialise(cache),
            collision_meshes=tuple(f.materialise(cache) for f in self.collision),
        )


def _ship_asset(store: _FileStore, asset: ObjectAsset) -> _ShippedAsset:
    return _ShippedAsset(
        asset, store.ship(asset.visual_mesh), tuple(store.ship(p) for p in asset.collision_meshes)
    )


def _node_cache() -> Path:
    """This node's cache folder for shipped files (the simgrasp cache, or a temporary one)."""
    cache = default_cache_dir()
    return Path(cache) if cache is not None else Path(tempfile.gettempdir()) / "simgrasp-ray"


def _spec_at(spec_text: str, local: Path) -> str:
    """``spec_text`` with the file it loads replaced by ``local``."""
    spec = parse_policy_spec(spec_text)
    return str(local) if spec.kind == "checkpoint" else f"{spec.target}:{local}"


#: Runs one task's items: ``run_chunk(items, run_dir=..., policy=...)`` -> their results.
ChunkRunner = Callable[..., list[Any]]


class _TrialActor:
    """A Ray actor: a policy built once, and one object's trials per call."""

    def __init__(self, policy_spec: str | None, source: ShippedFile | None, policy: Any) -> None:
        self.error: str | None = None
        self.policy: Policy | None = None
        try:
            if policy_spec is None:
                self.policy = policy
            else:
                from simgrasp.policies import make_policy

                if source is not None:
                    policy_spec = _spec_at(policy_spec, source.materialise(_node_cache()))
                self.policy = make_policy(policy_spec)
        except Exception as error:  # noqa: BLE001 - reported by the driver, in one line
            self.error = f"{type(error).__name__}: {error}"

    def run(
        self, run_chunk: ChunkRunner, shipped: Sequence[tuple[Any, tuple[_ShippedAsset, ...]]]
    ) -> tuple[list[Any], str] | str:
        """The results of one task's items (each with its assets' meshes at their shipped
        copies) and the tracebacks they logged; or why the actor has no policy."""
        if self.policy is None:
            return self.error or "the worker has no policy"
        cache = _node_cache()
        items = [
            _with_assets(item, tuple(asset.local(cache) for asset in assets))
            for item, assets in shipped
        ]
        # The task's folder only catches its errors.log; removed with it, so a node keeps none.
        with tempfile.TemporaryDirectory(prefix="simgrasp-ray-run-") as scratch:
            records = run_chunk(items, run_dir=Path(scratch), policy=self.policy)
            log = Path(scratch) / "errors.log"
            errors = log.read_text() if log.is_file() else ""
        return records, errors


def _assets_of(item: Any) -> tuple[ObjectAsset, ...]:
    """An item's objects: a clutter scene's ``assets``, or a trial's one ``asset``."""
    return tuple(item.assets) if hasattr(item, "assets") else (item.asset,)


def _with_assets(item: Any, assets: tuple[ObjectAsset, ...]) -> Any:
    """``item`` with its objects replaced by ``assets`` (as :func:`_assets_of` reads them)."""
    return (
        replace(item, assets=assets) if hasattr(item, "assets") else replace(item, asset=assets[0])
    )


def connect(backend: RayBackend, workers: int | None) -> int:
    """Start or join the Ray runtime (once per process); returns the actor count:
    ``workers``, or one per CPU of the cluster."""
    try:
        import ray
    except ImportError:
        raise UserError(
            '--backend ray needs the optional dependency ray: pip install -e ".[ray]"'
        ) from None
    if not ray.is_initialized():
        options: dict[str, Any] = {"log_to_driver": False, "include_dashboard": False}
        if backend.address is None:
            options["num_cpus"] = workers
        else:
            options["address"] = backend.address
        try:
            ray.init(**options)
        except (ConnectionError, RuntimeError, ValueError) as error:
            raise UserError(f"cannot reach the Ray cluster {backend.address!r}: {error}") from None
    return workers or max(1, int(ray.cluster_resources().get("CPU", 1)))


def run_on_ray(
    chunks: Sequence[Sequence[Any]],
    run_chunk: ChunkRunner,
    policy: Policy,
    policy_spec: str | None,
    backend: RayBackend,
    workers: int | None,
    errors_log: Path,
) -> Iterator[list[Any]]:
    """``run_chunk``'s results of each chunk (a list per chunk: trial records, or clutter
    scene results), in the order of ``chunks``, computed by Ray actors. A chunk's items are
    dataclasses with an ``asset`` (an object's trials, or its trial specs) or ``assets`` (a
    clutter scene): each asset's meshes are shipped. Tracebacks are appended to
    ``errors_log``."""
    import ray
    from ray.exceptions import RayActorError
    from ray.util import ActorPool

    actors_n = connect(backend, workers)
    store = _FileStore()
    source = parse_policy_spec(policy_spec).source if policy_spec is not None else None
    shipped_source = store.ship(source) if source is not None else None
    actor_class = ray.remote(num_cpus=1)(_TrialActor)
    actors: list[Any] = [
        actor_class.remote(policy_spec, shipped_source, None if policy_spec else policy)
        for _ in range(actors_n)
    ]
    assets: dict[str, _ShippedAsset] = {}

    def shipped(asset: ObjectAsset) -> _ShippedAsset:
        if asset.name not in assets:
            assets[asset.name] = _ship_asset(store, asset)
        return assets[asset.name]

    def payload(chunk: Sequence[Any]) -> list[tuple[Any, tuple[_ShippedAsset, ...]]]:
        return [(item, tuple(map(shipped, _assets_of(item)))) for item in chunk]

    pool = ActorPool(actors)  # hands each task to an idle actor; results in submission order
    try:
        for chunk in chunks:
            pool.submit(
                lambda actor, shipped: actor.run.remote(run_chunk, shipped),
                payload(chunk),
            )
        while pool.has_next():
            yield _received(pool, errors_log, RayActorError)
    finally:
        for actor in actors:
            ray.kill(actor)


def _received(pool: Any, errors_log: Path, actor_error: type[Exception]) -> list[Any]:
    try:
        result = pool.get_next()
    except actor_error:
        raise UserError(
            "a Ray worker died (killed, or out of memory); the rows received so far are "
            "kept: continue with --resume"
        ) from None
    if isinstance(result, str):
        raise UserError(f"a Ray worker could not build its policy: {result}")
    records, errors = result
    if errors:
        with errors_log.open("a") as log:
            log.write(errors)
    return records
