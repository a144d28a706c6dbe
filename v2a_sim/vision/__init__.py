"""Perception front end (paper section 4, Table 5): rendered image -> objects and attributes.

Modules: ``camera`` (pinhole geometry of the scene camera), ``labels``
(attribute vocabularies, catalogue prototypes), ``data`` (rendered splits as
arrays), ``nets`` (SegNet, ResNet-34 AttrNet), ``segment`` (instance coding),
``train``, ``pipeline``, ``evaluate`` (Table 5), ``infer`` (scene records),
``config`` (configurations, checkpoints), ``scenes`` (scene-only splits).
Heavy modules (torch) are imported by the functions that need them.
"""
