"""Baseline models that learn the V2A task."""
