"""Seeing a run: the rerun live/saved recording, matplotlib figures and a progress bar.

* :mod:`hybridvs.viz.rerun_log`: stream a run to rerun (``--viewer save|spawn|serve|none``).
* :mod:`hybridvs.viz.figures`: the paper's panels as PNG files.
* :mod:`hybridvs.viz.progress`: a quiet-when-not-a-terminal progress bar.

The submodules are imported on demand so that ``import hybridvs`` does not pull in rerun or
matplotlib.
"""
