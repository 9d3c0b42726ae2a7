"""The MuJoCo engine: the MJCF model written from `Parameters`, batched roll-outs (a single run
is a batch of one) and the measurements taken from MuJoCo's own sensors."""
