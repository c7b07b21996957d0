"""Benchmarks for graspregion: ratios against baselines measured in the same run, medians."""
