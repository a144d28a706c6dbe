"""The V2A-Sim dataset generator (docs/dataset.md).

``runner.generate(out, preset, seed, workers)`` writes DIR/<split>/scenes.jsonl,
DIR/<split>/instructions.jsonl and DIR/dataset.json; ``programs.execute`` runs an
instruction's functional program on a scene; ``stats.compute`` counts a dataset.
"""
