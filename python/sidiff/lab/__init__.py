"""The comparison lab: sidiff and other differentiators on the same data.

``python3 -m sidiff compare --out DIR [--quick]`` (``make compare`` for the
full run with the peer packages): every method of :mod:`.methods` (the
sidiff cascade in Case 1 and Case 2, the baselines of ``sidiff.baselines``,
pynumdiff and derivative when installed) on every scenario of
:mod:`.scenarios` (the simulated bench, synthetic signals with exact
derivatives), tuned the same way (:mod:`.tuning`), scored on held-out seeds
(:mod:`.metrics`), timed, reported (:mod:`.report`).
"""
