"""Reproduction experiments: train many agents per budget on each platform, judge them
in gymnasium's CartPole-v0 and report the paper's metrics (docs/experiment.md).

``runner``     the grid, the resumable ``agents.csv``, the tasks
``executors``  where tasks run: a local process pool (default) or a dask cluster
``report``     metrics, the Markdown table beside the paper's numbers, Fig. 5-like PNGs
``render``     an animated GIF of one episode of a policy
"""
