"""The OpenSim engine: the same mechanism built as an OpenSim model, run by OpenSim's Manager,
and written as `.osim`."""
