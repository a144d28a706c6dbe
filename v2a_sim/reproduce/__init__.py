"""``v2a reproduce``: every published figure from one command.

A run is a chain of stages (``stages.STAGES``: generate, stats, reference
baselines, learned baselines, vision, inferred-attribute rows, agreement,
physical evaluation), each a function of its settings, its upstream stages
and the code it runs. ``runner.run`` computes every stage's key first, reruns
only the stages whose key changed (and the upstream ones whose large files are
gone), and writes ``results/NAME/summary.json`` and ``summary.md``; the
README's tables are generated from that summary (``tools/readme_tables.py``).
"""
