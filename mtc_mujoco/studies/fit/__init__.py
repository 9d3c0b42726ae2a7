"""Fitting `Parameters` fields to a measured trace, and the tendon force a force-plate trace
implies.
"""
