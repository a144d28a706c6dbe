"""``v2a render``: images, depth and segmentation masks of scenes from the MuJoCo twin.

``v2a render --scene FILE --out DIR`` writes DIR/rgb.png, DIR/depth.npy and
DIR/seg.png; ``v2a render --data DIR --split S [--limit N]`` writes
DIR/S/images/<index>_rgb.png (and _depth.npy, _seg.png) for the scene records
of DIR/S/scenes.jsonl, skipping scenes whose three files already exist
(``--workers K`` renders in K spawned processes; same bytes).
"""
from __future__ import annotations

from pathlib import Path

from engine.errors import V2AError

from ._common import add_backend_args, add_scene_args, emit, load_scene, out_dir


CAMERAS = ("scene_cam", "top_cam", "wrist_cam")


def register(sub) -> None:
    p = sub.add_parser("render", help="render RGB, depth and segmentation of a scene or a dataset split")
    src = p.add_mutually_exclusive_group(required=True)
    add_scene_args(p, group=src)
    src.add_argument("--data", metavar="DIR", help="dataset directory with DIR/<split>/scenes.jsonl")
    p.add_argument("--out", metavar="DIR", help="output directory (with --scene)")
    p.add_argument("--split", metavar="S", help="split to render (with --data)")
    p.add_argument("--limit", type=int, metavar="N", help="render at most the first N scenes")
    p.add_argument("--workers", type=int, default=1, metavar="K", help="processes rendering in parallel (with --data)")
    add_backend_args(p)
    p.add_argument("--width", type=int, default=480, help="image width (16..1280)")
    p.add_argument("--height", type=int, default=320, help="image height (16..960)")
    p.add_argument("--camera", default="scene_cam", help="camera name (scene_cam, top_cam, wrist_cam)")
    p.add_argument("--meshes", choices=("auto", "pack", "procedural"), default=None,
                   help="mesh source (default: env V2A_MESHES, else the pack when present)")
    p.set_defaults(func=run)


def _records(path: Path, limit):
    """(index, record) of the split's scene records, each checked as the engine reads it."""
    from engine import scene as scene_mod
    from v2a_sim.evaluation.data import read_jsonl
    out = []
    for line_no, rec in read_jsonl(path, "scenes", numbered=True):
        if limit is not None and len(out) >= limit:
            break
        where = f"{path} line {line_no}: "
        idx = rec.get("index", line_no - 1) if isinstance(rec, dict) else line_no - 1
        if type(idx) is not int or not 0 <= idx < 10**9:
            raise V2AError(f"{where}field 'index' must be a non-negative integer")
        scene_mod.from_record(rec, where=where, max_objects=scene_mod.MAX_OBJECTS)
        out.append((idx, rec))
    return out


def _render_one(job) -> int:
    """Worker: render one scene record (each process has its own GL context)."""
    from v2a_sim.sim import render as R
    index, rec, images, kw = job
    R.render_scene(rec, images, prefix=f"{index}_", **kw)
    return index


def _render_split(args, kw) -> dict:
    from tqdm import tqdm

    from v2a_sim.sim import render as R
    if not args.split:
        raise V2AError("--data needs --split S")
    if args.limit is not None and args.limit < 0:
        raise V2AError("--limit must be >= 0")
    if args.workers < 1:
        raise V2AError("--workers must be >= 1")
    from v2a_sim.evaluation.data import split_name
    split_dir = Path(args.data) / split_name(args.split)
    images = split_dir / "images"
    records = _records(split_dir / "scenes.jsonl", args.limit)
    todo = [(i, rec, images, kw) for i, rec in records
            if not all(p.is_file() for p in R.output_paths(images, f"{i}_").values())]
    from v2a_sim import backends
    bar = tqdm(total=len(todo), desc=f"render {args.split}", unit="scene", disable=None)
    # a worker on another machine writes there: --backend ray with --address wants a shared folder
    backends.map(_render_one, todo, workers=args.workers, backend=args.backend, address=args.address, chunk=4,
                 progress=bar.update)
    bar.close()
    return {"split": args.split, "dir": str(images), "scenes": len(records), "rendered": len(todo),
            "skipped": len(records) - len(todo)}


def run(args) -> int:
    if not (16 <= args.width <= 1280 and 16 <= args.height <= 960):
        raise V2AError(f"--width and --height must be within 16..1280 and 16..960, got {args.width}x{args.height}")
    if args.camera not in CAMERAS:
        raise V2AError(f"--camera must be one of {', '.join(CAMERAS)}, got {args.camera[:40]!r}")
    from v2a_sim.sim import glbackend
    backend = glbackend.select()
    kw = dict(width=args.width, height=args.height, camera=args.camera, mesh_mode=args.meshes)
    if args.scene:
        if not args.out:
            raise V2AError("--scene needs --out DIR")
        scene = load_scene(args)  # every field checked before the twin is built
        out_dir(args.out, "--out")
        from v2a_sim.sim import render as R
        paths = R.render_scene(scene, args.out, **kw)
        out = {"scene": args.scene, "files": {k: str(v) for k, v in paths.items()}}
    else:
        out = _render_split(args, kw)
    out.update(backend=backend, width=args.width, height=args.height, camera=args.camera)
    emit(out)
    return 0
