"""``v2a plan`` and ``v2a check``: the engine on one scene."""
from __future__ import annotations

from engine import checker, planner, tasks
from engine.world import World

from ._common import add_task_args, emit, load_scene, params, targets


def register(sub) -> None:
    p = sub.add_parser("plan", help="print the shortest plan (or INVALID) as JSON")
    add_task_args(p)
    p.set_defaults(func=run_plan)
    c = sub.add_parser("check", help="print the engine's verdict on a plan as JSON")
    add_task_args(c)
    c.add_argument("--plan", required=True, help='tokens separated by spaces, or a JSON list')
    c.set_defaults(func=run_check)


def _setup(args):
    w = World(load_scene(args))
    t = tasks.get(args.task)
    tg, pr = tasks.validate(t, targets(args.targets), params(args.param), w.n)
    return w, t, tg, pr


def run_plan(args) -> int:
    w, t, tg, pr = _setup(args)
    r = planner.solve(w, t.name, tg, pr)
    emit({"task": t.name, "targets": list(tg), "params": pr, "valid": r.plan is not None,
          "plan": planner.tokens_for(r), "length": len(r.plan or []), "reason": r.reason,
          "expanded": r.expanded})
    return 0


def run_check(args) -> int:
    w, t, tg, pr = _setup(args)
    v = checker.check(w, args.plan, t.name, tg, pr)
    out = v.as_dict()
    out.update(task=t.name, targets=list(tg), params=pr)
    emit(out)
    return 0
