"""Log review: read MCAP recordings robustly, summarise, plot, export, compare, recover.

One job per module: ``reader`` (columns out of a file, whole or damaged), ``summary``,
``plot``, ``export``, ``compare``, ``recover``; ``synthetic`` writes a known log for tests and
benchmarks.
"""
