"""Evaluation protocol (spec section 7) and reference baselines.

``data`` reads a split and a predictions file, ``metrics`` judges every
prediction with the symbolic engine and computes SR, VSR, ISR, HSR, E_score
and A_acc, ``report`` writes Markdown and the per-task chart, ``baselines``
makes the oracle, invalid, random and blind-prior predictions, ``synthetic``
writes a small dataset for tests and benchmarks without the generator.
"""
