"""The speed benchmarks of `mtc-mujoco bench`: each figure a ratio of timings taken in one
process.
"""
