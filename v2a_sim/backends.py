"""Where rollouts (and renders) run: local processes or a Ray cluster, with the same results.

``map(fn, items, key=..., workers=W, backend="local"|"ray", address=None)`` returns
``[fn(x) for x in items]``, in the items' order, whatever the backend or worker
count.  ``fn`` must be a module-level function (it is sent by reference to the
workers) that keeps its own per-process cache of what ``key`` names, as
:func:`v2a_sim.control.verdict.compare.run_job` keeps the last scene's Physics.  Items are
cut into chunks of consecutive items with the same key (a scene's plans), at most
``chunk`` long, and each chunk runs in one worker, in order: a scene is built once
per chunk at most, and the Physics is reset between plans, so a rollout's result
does not depend on which worker ran it or what it ran before
(tests/test_control_reuse.py).

* ``local`` (default): ``workers`` spawned processes (``workers=1`` runs in this
  process); no extra dependency.
* ``ray``: ``workers`` Ray actors (default: the cluster's CPUs), each a long-lived
  process that keeps its scene cache between chunks; ``address`` is ``None``
  (start a private local instance, bound to loopback), ``"auto"`` (the cluster
  that ``ray start`` set up on this machine) or ``HOST:PORT``.  Ray is the optional
  extra ``v2a-sim[ray]``.

:func:`imap` is the streaming form: it yields ``(index, result)`` as chunks finish
(completion order), so a caller can append each result to a cache and show
progress; :func:`map` puts them back in order.
"""
from __future__ import annotations

import os
from collections.abc import Callable, Iterator

from engine.errors import V2AError

BACKENDS = ("local", "ray")
CHUNK = 16  # items per chunk at most: a scene's plans, cut so that W workers stay busy to the end
LOOPBACK_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"
ENV_KEYS = ("MUJOCO_GL", "PYOPENGL_PLATFORM", "V2A_MESHES")  # sent to every worker


def chunks(items: list, key: Callable | None, size: int = CHUNK) -> list:
    """[(first index, items)] of consecutive items that share a key, each at most ``size`` long."""
    out, start = [], 0
    for i in range(1, len(items) + 1):
        if i == len(items) or i - start >= size or (key is not None and key(items[i]) != key(items[start])):
            if i > start:
                out.append((start, items[start:i]))
            start = i
    return out


def _run_chunk(fn, part) -> list:
    return [fn(x) for x in part]


def _env() -> dict:
    return {k: os.environ[k] for k in ENV_KEYS if k in os.environ}


def _init_env(env: dict) -> None:
    os.environ.update(env)


def imap(fn, items, key=None, workers: int = 1, backend: str = "local", address: str | None = None,
         chunk: int = CHUNK) -> Iterator:
    """Yield ``(index, fn(items[index]))`` for every item, as chunks finish."""
    items = list(items)
    if backend not in BACKENDS:
        raise V2AError(f"--backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    if workers is not None and workers < 1:
        raise V2AError(f"--workers must be at least 1, got {workers}")
    if not items:
        return
    parts = chunks(items, key, chunk)
    if backend == "ray":
        yield from _ray(fn, parts, workers, address)
    elif (workers or 1) == 1 or len(parts) == 1:
        for start, part in parts:
            for j, x in enumerate(part):
                yield start + j, fn(x)
    else:
        yield from _local(fn, parts, workers)


def map(fn, items, key=None, workers: int = 1, backend: str = "local", address: str | None = None,
        chunk: int = CHUNK, progress: Callable | None = None) -> list:
    """``[fn(x) for x in items]`` on the backend; ``progress(n)`` is called as n more finish."""
    items = list(items)
    out = [None] * len(items)
    for i, r in imap(fn, items, key, workers, backend, address, chunk):
        out[i] = r
        if progress is not None:
            progress(1)
    return out


def _local(fn, parts, workers: int) -> Iterator:
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    with ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"), initializer=_init_env,
                             initargs=(_env(),)) as pool:
        # keep 2 chunks a worker in flight: enough to hide the hand-over, few enough that a killed
        # run has not sent out (and lost) much more than it finished
        todo, running = list(reversed(parts)), {}
        while todo or running:
            while todo and len(running) < 2 * workers:
                start, part = todo.pop()
                running[pool.submit(_run_chunk, fn, part)] = start
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for f in sorted(done, key=lambda f: running[f]):
                start = running.pop(f)
                for j, r in enumerate(f.result()):
                    yield start + j, r


# ------------------------------------------------------------------ Ray
def ray_module():
    """The ray package, or a V2AError that says how to install it."""
    try:
        import ray
    except ImportError as exc:
        raise V2AError(f"--backend ray needs Ray: pip install 'v2a-sim[ray]' ({exc})") from None
    return ray


def ray_init(address: str | None = None, num_cpus: int | None = None) -> bool:
    """Connect to (or start) Ray; True when this call started it (the caller shuts it down).

    A private instance (``address=None``) binds only to 127.0.0.1 and has no dashboard."""
    ray = ray_module()
    if ray.is_initialized():
        return False
    kw = dict(include_dashboard=False, log_to_driver=False, configure_logging=False)
    if address is None:  # the workers inherit this process's environment (and can be the ones Ray prestarts)
        # Ray turns a 127.0.0.1 node address into the machine's outward one and then listens on every
        # interface; with clusters switched off it takes the loopback address and binds only there
        # (the environment variable for the processes it starts, the constant for this one)
        os.environ[LOOPBACK_ENV] = "0"
        from ray._private import ray_constants
        ray_constants.ENABLE_RAY_CLUSTER = False
        kw.update(num_cpus=num_cpus)
    else:  # a cluster's workers were started by `ray start`: send the variables the rollouts read
        kw.update(address=address, runtime_env={"env_vars": _env()})
    try:
        ray.init(**kw)
    except Exception as exc:  # a connection error is bad input (a wrong --address), not a crash
        raise V2AError(f"cannot start or reach Ray at {address or 'a local instance'}: {exc}") from None
    return True


_ACTOR = None


def _actor_class():
    global _ACTOR
    if _ACTOR is None:
        ray = ray_module()

        @ray.remote(num_cpus=1)
        class ChunkWorker:
            """One long-lived worker: the function's per-process scene cache survives between chunks."""

            def run(self, fn, part):
                return _run_chunk(fn, part)

        _ACTOR = ChunkWorker
    return _ACTOR


def _ray(fn, parts, workers, address) -> Iterator:
    ray = ray_module()
    started = ray_init(address, num_cpus=workers)
    try:
        cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
        # an actor holds a CPU: more actors than the cluster has CPUs would wait for ever, and the chunks
        # handed to them with them
        n = min(workers or cpus, cpus, len(parts))
        actors = [_actor_class().remote() for _ in range(n)]
        fn_ref = ray.put(fn)
        # two chunks queued per actor at most, as the local pool keeps a worker
        todo, running, idle = list(reversed(parts)), {}, actors + actors
        while todo or running:
            while todo and idle:
                a = idle.pop()
                start, part = todo.pop()
                running[a.run.remote(fn_ref, part)] = (start, a)
            done, _ = ray.wait(list(running), num_returns=1)
            for ref in done:
                start, a = running.pop(ref)
                idle.append(a)
                for j, r in enumerate(ray.get(ref)):
                    yield start + j, r
        for a in actors:
            ray.kill(a)
    finally:
        if started:
            ray.shutdown()
