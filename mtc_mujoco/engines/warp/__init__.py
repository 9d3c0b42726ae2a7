"""MuJoCo Warp, a backend of the MuJoCo engine: the same model and measurements, stepped by
`mujoco_warp` on a CPU or CUDA device (`--backend warp`)."""
